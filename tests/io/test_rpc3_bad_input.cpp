// Bad files must give a FileError that names the file, the problem and where; never a crash and
// never an allocation the file's size does not justify (the sanitizer build and the fuzzer
// check the latter; these tests pin the messages).

#include "io_test_support.hpp"
#include "rpc3_records.hpp"
#include "rigdrive/io/file_error.hpp"
#include "rigdrive/io/rpc3.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace rigdrive::io {
namespace {

const std::string kName = "bad.rsp";

std::vector<std::uint8_t> good_file() {
  Rpc3WriteOptions o;
  o.pts_per_frame = 256;
  o.frames_per_group = 2;
  o.date = "";
  return encode_rpc3(test::test_history(3, 5 * 256), o);  // 5 frames: 3 groups, last one padded
}

using rigdrive::test::rpc3_set_key;
using rigdrive::test::rpc3_set_value;

// The FileError message for reading `b`, or "" if it read.
std::string error_of(const std::vector<std::uint8_t>& b) {
  try {
    read_rpc3_from_memory(b, kName);
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), kName);
    EXPECT_EQ(std::string(e.what()).rfind(kName + ": ", 0), 0u) << "message starts with the file name";
    return e.what();
  }
  return "";
}

#define EXPECT_ERROR_MENTIONS(bytes, ...)                                           \
  do {                                                                              \
    const std::string message = error_of(bytes);                                    \
    ASSERT_FALSE(message.empty()) << "the file was accepted";                       \
    for (const char* part : {__VA_ARGS__}) {                                        \
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message; \
    }                                                                               \
  } while (0)

TEST(Rpc3BadInput, TheGoodFileReads) { EXPECT_EQ(error_of(good_file()), ""); }

TEST(Rpc3BadInput, Truncated) {
  auto b = good_file();
  b.resize(b.size() - 1);
  EXPECT_ERROR_MENTIONS(b, "truncated", "FRAMES=5");
  b.resize(b.size() - 4000);
  EXPECT_ERROR_MENTIONS(b, "truncated");
  b.resize(1000);  // inside the header
  EXPECT_ERROR_MENTIONS(b, "truncated header", "NUM_HEADER_BLOCKS");
  b.resize(100);
  EXPECT_ERROR_MENTIONS(b, "truncated", "100 bytes");
  EXPECT_ERROR_MENTIONS(std::vector<std::uint8_t>{}, "truncated");
}

TEST(Rpc3BadInput, HeaderCountsDisagreeWithSize) {
  auto b = good_file();
  b.resize(b.size() + 6, 0);  // a few stray bytes, not a 512-byte record fill
  EXPECT_ERROR_MENTIONS(b, "disagree", "CHANNELS=3");
  b = good_file();
  rpc3_set_value(b, "FRAMES", "4");  // 2 whole groups expected, 3 present
  EXPECT_ERROR_MENTIONS(b, "disagree", "FRAMES=4");
  b = good_file();
  rpc3_set_value(b, "FRAMES", "9");
  EXPECT_ERROR_MENTIONS(b, "truncated", "FRAMES=9");
  b = good_file();
  rpc3_set_value(b, "CHANNELS", "4");
  EXPECT_ERROR_MENTIONS(b, "CHANNELS=4");
}

TEST(Rpc3BadInput, UnknownFormatAndDataType) {
  auto b = good_file();
  rpc3_set_value(b, "FORMAT", "BINARY_VAX");
  EXPECT_ERROR_MENTIONS(b, "unknown FORMAT 'BINARY_VAX'", "record 0");
  rpc3_set_value(b, "FORMAT", "ASCII");
  EXPECT_ERROR_MENTIONS(b, "ASCII", "not supported");
  b = good_file();
  rpc3_set_value(b, "DATA_TYPE", "DOUBLE");
  EXPECT_ERROR_MENTIONS(b, "unknown DATA_TYPE 'DOUBLE'", "record");
  b = good_file();
  rpc3_set_value(b, "FILE_TYPE", "MATRIX");
  EXPECT_ERROR_MENTIONS(b, "FILE_TYPE='MATRIX'");
}

TEST(Rpc3BadInput, MissingRequiredKey) {
  for (const char* key : {"CHANNELS", "DELTA_T", "PTS_PER_FRAME", "PTS_PER_GROUP", "FRAMES"}) {
    auto b = good_file();
    rpc3_set_key(b, key, "RENAMED");
    EXPECT_ERROR_MENTIONS(b, "required key", key);
  }
  auto b = good_file();
  rpc3_set_key(b, "FORMAT", "FORMATS");
  EXPECT_ERROR_MENTIONS(b, "not an RPC III file", "FORMAT");
  b = good_file();
  rpc3_set_key(b, "NUM_PARAMS", "X");
  EXPECT_ERROR_MENTIONS(b, "record 2", "NUM_PARAMS");
}

TEST(Rpc3BadInput, AbsurdSizesAreRejectedBeforeAllocating) {
  auto b = good_file();
  rpc3_set_value(b, "CHANNELS", "1000000000");
  EXPECT_ERROR_MENTIONS(b, "CHANNELS", "1000000000", "outside");
  b = good_file();
  rpc3_set_value(b, "CHANNELS", "1e9");
  EXPECT_ERROR_MENTIONS(b, "CHANNELS", "outside");
  b = good_file();
  rpc3_set_value(b, "PTS_PER_GROUP", "1099511627776");
  EXPECT_ERROR_MENTIONS(b, "PTS_PER_GROUP", "outside");
  b = good_file();
  rpc3_set_value(b, "PTS_PER_FRAME", "8388608");
  rpc3_set_value(b, "PTS_PER_GROUP", "16777216");
  rpc3_set_value(b, "FRAMES", "2147483647");
  rpc3_set_value(b, "CHANNELS", "4096");
  EXPECT_ERROR_MENTIONS(b, "FRAMES=2147483647");
  b = good_file();
  rpc3_set_value(b, "NUM_HEADER_BLOCKS", "9223372036854775807");  // x 512 would overflow
  EXPECT_ERROR_MENTIONS(b, "NUM_HEADER_BLOCKS", "truncated header");
  b = good_file();
  rpc3_set_value(b, "NUM_PARAMS", "5000");
  EXPECT_ERROR_MENTIONS(b, "NUM_PARAMS", "outside");
  b = good_file();
  rpc3_set_value(b, "NUM_HEADER_BLOCKS", "-3");
  EXPECT_ERROR_MENTIONS(b, "NUM_HEADER_BLOCKS", "outside");
}

TEST(Rpc3BadInput, NonsenseValues) {
  auto b = good_file();
  rpc3_set_value(b, "CHANNELS", "five");
  EXPECT_ERROR_MENTIONS(b, "CHANNELS", "'five' is not an integer", "byte offset");
  b = good_file();
  rpc3_set_value(b, "DELTA_T", "0.0");
  EXPECT_ERROR_MENTIONS(b, "DELTA_T", "positive");
  b = good_file();
  rpc3_set_value(b, "DELTA_T", "fast");
  EXPECT_ERROR_MENTIONS(b, "DELTA_T", "'fast'");
  b = good_file();
  rpc3_set_value(b, "PTS_PER_GROUP", "700");
  EXPECT_ERROR_MENTIONS(b, "PTS_PER_GROUP=700", "multiple of PTS_PER_FRAME");
  b = good_file();
  rpc3_set_value(b, "SCALE.CHAN_2", "big");
  EXPECT_ERROR_MENTIONS(b, "SCALE.CHAN_2", "'big'");
}

TEST(Rpc3BadInput, MissingFileNamesThePath) {
  try {
    read_rpc3("/nonexistent/dir/drive.drv");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), "/nonexistent/dir/drive.drv");
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

TEST(Rpc3BadInput, ToleratedOddities) {
  // A fill of the data to a whole 512-byte record, a missing SCALE and a Fortran D exponent still
  // read, with warnings where something was assumed. Tiny frames make the data end off a record
  // boundary: 1 channel x 3 frames x 4 points x 2 bytes = 24 bytes, filled to 512.
  Rpc3WriteOptions o;
  o.pts_per_frame = 4;
  o.frames_per_group = 1;
  auto b = encode_rpc3(test::test_history(1, 12), o);
  b.resize(b.size() + 488, 0);
  rpc3_set_value(b, "DELTA_T", "4.8828125D-03");
  rpc3_set_key(b, "SCALE.CHAN_1", "SCALE_CHAN_1_X");
  Rpc3File f;
  ASSERT_NO_THROW(f = read_rpc3_from_memory(b, kName));
  EXPECT_DOUBLE_EQ(f.history.sample_rate(), 204.8);
  EXPECT_EQ(f.warnings.size(), 2u);
  EXPECT_EQ(f.scales[0], 1.0);
  b.resize(b.size() + 1, 0);  // one byte past the record fill is no longer a fill
  EXPECT_ERROR_MENTIONS(b, "disagree", "too many");
}

}  // namespace
}  // namespace rigdrive::io

// A file the fuzzer found: DELTA_T so small that 1/DELTA_T is finite but far above any sample
// rate. It must be refused as a bad file, naming the key, not escape as another exception.
TEST(Rpc3FuzzRegression, TinyDeltaTIsAFileErrorNamingTheKey) {
  const std::string path = std::string(RIGDRIVE_TEST_DATA_DIR) + "/rpc3/fuzz-crash-delta-t-tiny.rsp";
  try {
    rigdrive::io::read_rpc3(path);
    FAIL() << "the file was read";
  } catch (const rigdrive::io::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("DELTA_T"), std::string::npos) << e.what();
  }
}
