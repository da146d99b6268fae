// The fuzzer's seed corpus (fuzz/corpus/rpc3/) must stay valid: every seed reads. Seeds are
// small files of every layout variant from our writer, the independent Python writer's files
// and the nCode file. Regenerate our writer's seeds with
//   RIGDRIVE_WRITE_FUZZ_SEEDS=fuzz/corpus/rpc3 build-io/tests/test_io --gtest_filter='Rpc3FuzzCorpus.*'

#include "io_test_support.hpp"
#include "rigdrive/io/rpc3.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace rigdrive::io {
namespace {

const std::filesystem::path kCorpus = std::filesystem::path(RIGDRIVE_TEST_DATA_DIR) / ".." / ".." / "fuzz" / "corpus" / "rpc3";

TEST(Rpc3FuzzCorpus, WriteSeedsWhenAsked) {
  const char* dir = std::getenv("RIGDRIVE_WRITE_FUZZ_SEEDS");
  if (dir == nullptr) GTEST_SKIP() << "set RIGDRIVE_WRITE_FUZZ_SEEDS=DIR to write the seeds";
  int k = 0;
  for (auto endian : {Rpc3Endian::Little, Rpc3Endian::Big}) {
    for (bool fp : {false, true}) {
      for (bool cut : {false, true}) {
        Rpc3WriteOptions o;
        o.endian = endian;
        o.floating_point = fp;
        o.short_last_group = cut;
        o.padding = k % 2 == 0 ? Rpc3Padding::Zeros : Rpc3Padding::LastValue;
        o.pts_per_frame = 16;  // tiny frames: small seeds the fuzzer can mutate quickly
        o.frames_per_group = 2;
        o.date = "";
        const std::string name = std::string(dir) + "/rigdrive-" + (endian == Rpc3Endian::Big ? "big" : "little") +
                                 (fp ? "-float" : "-int16") + (cut ? "-short" : "-padded") + ".rsp";
        write_rpc3(name, test::test_history(1 + 2 * (k % 2), 16 * 3 + 5), o);
        ++k;
      }
    }
  }
}

TEST(Rpc3FuzzCorpus, EverySeedReads) {
  int seeds = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kCorpus)) {
    ++seeds;
    EXPECT_NO_THROW(read_rpc3(entry.path().string())) << entry.path();
  }
  EXPECT_GE(seeds, 10);
}

}  // namespace
}  // namespace rigdrive::io
