#pragma once
// The process's resident memory (VmRSS of /proc/self/status), for the tests and benchmarks that
// show a long stream's memory stays flat.

#include <fstream>
#include <string>

namespace rigdrive::test {

// KiB, or -1 where /proc/self/status has no VmRSS line.
inline long resident_kib() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      long kib = 0;
      in >> kib;
      return kib;
    }
    in.ignore(1 << 20, '\n');
  }
  return -1;
}

}  // namespace rigdrive::test
