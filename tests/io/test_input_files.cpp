// Inputs that are not what they claim: a FIFO (whose open would wait for a writer forever), a
// directory, a header with CHANNELS twice, and file bytes that would reach the terminal as escape
// sequences. Each is refused with a message that names the file and shows the bytes quoted.
#include "io_test_support.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/file_error.hpp"
#include "rigdrive/io/quoted.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rpc3_records.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

namespace rigdrive::io {
namespace {

std::string message_reading(const std::string& path) {
  try {
    read_rpc3(path);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

std::string message_reading(const std::vector<std::uint8_t>& bytes) {
  try {
    read_rpc3_from_memory(bytes, "odd.rsp");
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(InputFiles, QuotedShowsOnlyPrintableAscii) {
  EXPECT_EQ(quoted_bytes("BINARY"), "'BINARY'");
  EXPECT_EQ(quoted_bytes("\x1B[2J\x07"), "'\\x1B[2J\\x07'");
  EXPECT_EQ(quoted_bytes("it's"), "'it\\x27s'");
  EXPECT_EQ(quoted_bytes(std::string("a\0b", 3)), "'a\\x00b'");
  EXPECT_EQ(quoted_bytes("\xC3\xA9"), "'\\xC3\\xA9'");
  EXPECT_EQ(quoted_bytes(std::string(200, 'x'), 10), "'xxxxxxxxxx...'");
}

TEST(InputFiles, AFifoIsRefusedNotWaitedOn) {
  test::ScratchDir dir;
  const std::string fifo = dir.file("pipe.rsp");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No writer ever opens the FIFO: a reader that opened it blocking would hang this test.
  const std::string m = message_reading(fifo);
  EXPECT_NE(m.find("pipe.rsp: is a FIFO, not a regular file"), std::string::npos) << m;
  EXPECT_THROW(require_regular_file(fifo), FileError);
  EXPECT_THROW(read_file_bytes(dir.path().string()), FileError);
  try {
    require_regular_file(dir.path().string());
    ADD_FAILURE() << "a directory is not an input file";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(require_regular_file(dir.file("absent")));  // the reader's own message says it is missing
}

TEST(InputFiles, ARepeatedLayoutKeyIsRefusedAVendorKeyKept) {
  Rpc3WriteOptions o;
  o.date = "";
  o.operation = "tool";
  // The OPERATION record becomes a second CHANNELS record, saying 5 where the first says 2.
  std::vector<std::uint8_t> b = encode_rpc3(test::test_history(2, 64), o);
  rigdrive::test::rpc3_set_value(b, "OPERATION", "5");
  rigdrive::test::rpc3_set_key(b, "OPERATION", "CHANNELS");
  const std::string m = message_reading(b);
  EXPECT_NE(m.find("key 'CHANNELS' appears twice"), std::string::npos) << m;
  EXPECT_NE(m.find("('2')"), std::string::npos) << m;
  EXPECT_NE(m.find("('5')"), std::string::npos) << m;
  // Two vendor records of one key are kept as they stand.
  std::vector<std::uint8_t> v = encode_rpc3(test::test_history(2, 64), o);
  rigdrive::test::rpc3_set_key(v, "OPERATION", "VENDOR_NOTE");
  rigdrive::test::rpc3_set_key(v, "FILE_TYPE", "VENDOR_NOTE");
  EXPECT_EQ(message_reading(v), "");
}

TEST(InputFiles, BytesFromTheFileAreQuotedInMessages) {
  std::vector<std::uint8_t> b = encode_rpc3(test::test_history(1, 16), {});
  rigdrive::test::rpc3_set_value(b, "DATA_TYPE", "\x1B]0;pwned\x07");
  const std::string m = message_reading(b);
  EXPECT_NE(m.find("unknown DATA_TYPE '\\x1B]0;pwned\\x07'"), std::string::npos) << m;
  EXPECT_EQ(m.find('\x1B'), std::string::npos) << "an escape byte reached the message";
}

}  // namespace rigdrive::io
