// "Another RPC III reader": tests/io/rpc3_reference.py, written independently from the layout in
// numpy, must read every variant our writer writes to exactly the values our reader finds, and
// read the nCode file exactly as our reader does.

#include "io_test_support.hpp"
#include "rigdrive/io/rpc3.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sys/wait.h>

namespace rigdrive::io {
namespace {

using test::ScratchDir;

// Our reader's view of `path`, dumped for the Python side: DUMP.txt (rate, samples, channels,
// then "name<TAB>unit" per channel) and DUMP.bin (float64 little-endian, channel after channel).
void dump(const Rpc3File& f, const std::string& prefix) {
  std::ofstream t(prefix + ".txt", std::ios::binary);
  char rate[64];
  std::snprintf(rate, sizeof rate, "%.17g", f.history.sample_rate());
  t << rate << "\n" << f.history.samples() << "\n" << f.history.channels() << "\n";
  for (Eigen::Index c = 0; c < f.history.channels(); ++c) t << f.history.info(c).name << "\t" << f.history.info(c).unit << "\n";
  std::ofstream b(prefix + ".bin", std::ios::binary);
  b.write(reinterpret_cast<const char*>(f.history.data().data()),
          static_cast<std::streamsize>(f.history.data().size() * static_cast<Eigen::Index>(sizeof(double))));
}

// Runs the reference reader's compare on (file, dump) pairs, "FILE DUMP ..." in `pairs`; returns
// its exit status and appends its output to `log`.
int reference_compare(const std::string& pairs, std::string& log) {
  const std::string cmd = std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                          "/rpc3_reference.py compare " + pairs + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) log += buf.data();
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Rpc3Reference, ReadsTheNcodeFileLikeOurReader) {
  ScratchDir dir;
  const std::string path = std::string(RIGDRIVE_TEST_DATA_DIR) + "/rpc3/ncode-5ch-250hz.rsp";
  dump(read_rpc3(path), dir.file("ncode"));
  std::string log;
  EXPECT_EQ(reference_compare("'" + path + "' '" + dir.file("ncode") + "'", log), 0) << log;
  EXPECT_NE(log.find("same values"), std::string::npos) << log;
}

TEST(Rpc3Reference, ReadsEveryVariantWeWrite) {
  ScratchDir dir;
  int k = 0;
  std::string pairs;
  for (auto endian : {Rpc3Endian::Little, Rpc3Endian::Big}) {
    for (bool fp : {false, true}) {
      for (auto pad : {Rpc3Padding::LastValue, Rpc3Padding::Zeros}) {
        for (bool cut : {false, true}) {
          for (Eigen::Index samples : {Eigen::Index{5 * 256 + 37}, Eigen::Index{3 * 256}}) {
            Rpc3WriteOptions o;
            o.endian = endian;
            o.floating_point = fp;
            o.padding = pad;
            o.short_last_group = cut;
            o.pts_per_frame = 256;
            o.frames_per_group = 4;
            const std::string path = dir.file("v" + std::to_string(k) + ".rsp");
            const std::string prefix = dir.file("v" + std::to_string(k));
            ++k;
            write_rpc3(path, test::test_history(3, samples), o);
            dump(read_rpc3(path), prefix);
            pairs += " '" + path + "' '" + prefix + "'";
          }
        }
      }
    }
  }
  // One Python start for all variants: the interpreter and numpy take longer than the reading.
  std::string log;
  EXPECT_EQ(reference_compare(pairs, log), 0) << log;
  std::size_t same = 0;
  for (std::size_t at = log.find("same values"); at != std::string::npos; at = log.find("same values", at + 1)) ++same;
  EXPECT_EQ(same, static_cast<std::size_t>(k)) << log;
}

}  // namespace
}  // namespace rigdrive::io
