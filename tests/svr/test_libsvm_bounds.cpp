// LIBSVM data is sparse text, the SVR's inputs dense: an index far past what the SVR can store
// (`1 2000000000:0.5` once gave std::bad_alloc, a 23-byte file with index 20000000 a 1.26 GB
// process) is refused naming the file and line before anything that size is allocated.
#include "rigdrive/svr/libsvm_format.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>

using namespace rigdrive::svr;

namespace {

std::string message_of(const std::string& text) {
  std::istringstream in(text);
  try {
    read_libsvm(in, "d.txt");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(LibsvmBounds, AnIndexPastTheBoundNamesFileAndLine) {
  const std::string m = message_of("0.5 1:1\n1 2000000000:0.5\n");
  EXPECT_NE(m.find("d.txt:2: feature index '2000000000' is beyond the 100000 inputs"), std::string::npos) << m;
  EXPECT_NE(message_of("1 20000000:0.5\n").find("d.txt:1:"), std::string::npos);
  EXPECT_NE(message_of("1 99999999999999999999999:0.5\n").find("d.txt:1:"), std::string::npos);
  // The bound itself is allowed.
  EXPECT_EQ(message_of("1 100000:0.5\n"), "");
}

TEST(LibsvmBounds, TooManyDenseValuesNamesTheLineOfTheLargestIndex) {
  // 1001 samples x 100000 inputs = 1.0e8 values and a bit: one more than the SVR stores densely.
  std::string text;
  for (int i = 0; i < 1000; ++i) text += "1 1:0.5\n";
  text += "1 3:1 100000:0.5\n";
  const std::string m = message_of(text);
  EXPECT_NE(m.find("d.txt:1001: feature index 100000 on this line makes 1001 samples x 100000 inputs"), std::string::npos)
      << m;
}

TEST(LibsvmBounds, FileBytesInMessagesAreQuoted) {
  const std::string m = message_of("1 \x1B[2J:0.5\n");
  EXPECT_NE(m.find("malformed feature index '\\x1B[2J'"), std::string::npos) << m;
  EXPECT_EQ(m.find('\x1B'), std::string::npos);
}
