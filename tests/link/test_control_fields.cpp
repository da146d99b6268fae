// A status or done line's key=value fields: words without '=' (the reply word, "ok") are not
// fields, a value keeps any '=' after the first, and a key asked for that is not there is "".
#include "rigdrive/link/control_protocol.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

using namespace rigdrive::link;

TEST(ControlFields, TheLinesWordsWithAnEqualsSignInOrder) {
  const std::string line = "done ok lost=0 note=a=b last_fault=none lost=7";
  const std::vector<std::pair<std::string, std::string>> want = {
      {"lost", "0"}, {"note", "a=b"}, {"last_fault", "none"}, {"lost", "7"}};
  EXPECT_EQ(parse_fields(line), want);
  EXPECT_EQ(field_value(line, "lost"), "0") << "the first of two";
  EXPECT_EQ(field_value(line, "note"), "a=b");
  EXPECT_EQ(field_value(line, "ok"), "") << "a word without '=' is no field";
  EXPECT_EQ(field_value(line, "rate_hz"), "");
  EXPECT_EQ(field_value("status rate_hz=204.8 actuators=2", "rate_hz"), "204.8");
}
