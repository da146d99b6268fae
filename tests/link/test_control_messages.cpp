// A request line reads back as the request it was made from, a bad line is refused with the
// word "refused", and a reply is told by its first word only.

#include "rigdrive/link/control_messages.hpp"

#include <gtest/gtest.h>

#include <string>
#include <variant>

using namespace rigdrive::link;

TEST(ControlMessages, RequestsReadBackAndBadLinesAreRefused) {
  for (const Verb v : {Verb::status, Verb::stop, Verb::estop, Verb::reset, Verb::disarm}) {
    const auto parsed = parse_request(format_request({v, 0, {}}));
    ASSERT_TRUE(std::holds_alternative<ControlRequest>(parsed));
    EXPECT_EQ(std::get<ControlRequest>(parsed).verb, v);
  }
  const auto play = parse_request("play 1234");
  ASSERT_TRUE(std::holds_alternative<ControlRequest>(play));
  EXPECT_EQ(std::get<ControlRequest>(play).drive_bytes, 1234U);
  for (const char* bad : {"play", "play 0", "play -5", "play 12x", "play 99999999999999999999999", "stop now", "jump"}) {
    const auto r = parse_request(bad);
    ASSERT_TRUE(std::holds_alternative<std::string>(r)) << bad;
    EXPECT_EQ(std::get<std::string>(r).rfind("refused ", 0), 0U) << bad;
  }
  EXPECT_EQ(reply_word("timeout no answer"), ReplyWord::timeout);
  EXPECT_EQ(reply_word("ok"), ReplyWord::ok);
  EXPECT_EQ(reply_word("okay"), ReplyWord::unknown);
}
