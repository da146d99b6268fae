// libFuzzer harness for the RPC III reader: any byte string must either read or raise FileError;
// a crash, a sanitizer report, a leak or an allocation beyond -rss_limit_mb is a bug.
// Seeds: fuzz/corpus/rpc3/ (small valid files of every layout variant and the nCode file).

#include "rigdrive/io/file_error.hpp"
#include "rigdrive/io/rpc3.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const rigdrive::io::Rpc3File f = rigdrive::io::read_rpc3_from_memory({data, size}, "fuzz-input");
    // What was read must be self-consistent, or a later stage would trip over it.
    if (f.history.channels() != f.layout.channels) std::abort();
    if (f.history.samples() > f.layout.frames * f.layout.pts_per_frame) std::abort();
    if (static_cast<long long>(f.scales.size()) != f.layout.channels) std::abort();
  } catch (const rigdrive::io::FileError&) {
    // The expected answer to a bad file.
  }
  return 0;
}
