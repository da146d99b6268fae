// The codec against PROTOCOL.md byte by byte. Expected payloads were produced independently with
// Python's struct module and a bitwise CRC-8/SAE-J1850 (see the comment on each vector), not by
// this codec.

#include "rigdrive/can/crc8.hpp"
#include "rigdrive/can/protocol.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <random>

using namespace rigdrive::can;

namespace {

void expect_payload(const Frame& f, std::uint32_t id, std::initializer_list<int> bytes) {
  EXPECT_EQ(f.id, id);
  ASSERT_EQ(f.dlc, bytes.size());
  int i = 0;
  for (const int b : bytes) {
    EXPECT_EQ(f.data[i], b) << "byte " << i << " of frame 0x" << std::hex << id;
    ++i;
  }
}

// Bitwise reference CRC, independent of the table in the library.
std::uint8_t crc8_bitwise(const std::uint8_t* p, std::size_t n) {
  unsigned crc = 0xFF;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 0x80U) ? ((crc << 1) ^ 0x1DU) & 0xFFU : (crc << 1) & 0xFFU;
  }
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

}  // namespace

TEST(Crc8, CheckValueOf123456789Is4B) {
  const char* text = "123456789";
  std::array<std::uint8_t, 9> bytes{};
  std::memcpy(bytes.data(), text, 9);
  EXPECT_EQ(crc8_sae_j1850(bytes), 0x4B);
}

TEST(Crc8, TableMatchesBitwiseOnRandomData) {
  std::mt19937 rng(5);
  std::array<std::uint8_t, 7> bytes{};
  for (int trial = 0; trial < 2000; ++trial) {
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    ASSERT_EQ(crc8_sae_j1850(bytes), crc8_bitwise(bytes.data(), bytes.size()));
  }
  EXPECT_EQ(crc8_sae_j1850({}), 0x00);  // init 0xFF xor-out 0xFF over nothing
}

TEST(Codec, SyncLayout) {
  // struct.pack("<I", 0x01020304)
  expect_payload(encode(Sync{0x01020304}), 0x080, {0x04, 0x03, 0x02, 0x01});
  Sync s;
  ASSERT_EQ(decode(encode(Sync{0x01020304}), s), DecodeError::none);
  EXPECT_EQ(s.tick, 0x01020304U);
}

TEST(Codec, EmcyLayout) {
  // struct.pack("<HBBI", 0x8130, 0x03, 0, 0xDEADBEEF), actuator 5 -> 0x085
  const Frame f = encode(Emcy{5, 0x8130, 0x03, 0xDEADBEEF});
  expect_payload(f, 0x085, {0x30, 0x81, 0x03, 0x00, 0xEF, 0xBE, 0xAD, 0xDE});
  Emcy e;
  ASSERT_EQ(decode(f, e), DecodeError::none);
  EXPECT_EQ(e.actuator, 5);
  EXPECT_EQ(e.error_code, 0x8130);
  EXPECT_EQ(e.status, 0x03);
  EXPECT_EQ(e.tick, 0xDEADBEEFU);
  Frame reserved = f;
  reserved.data[3] = 1;
  EXPECT_EQ(decode(reserved, e), DecodeError::reserved_bits);
}

TEST(Codec, FeedbackLayout) {
  // p = struct.pack("<iHB", -123456, 0x2345, 0x05); p + crc8(p), actuator 3 -> 0x183
  const Frame f = encode(Feedback{3, -123456, tick_low(0x12345), 0x05});
  expect_payload(f, 0x183, {0xC0, 0x1D, 0xFE, 0xFF, 0x45, 0x23, 0x05, 0x2A});
  Feedback fb;
  ASSERT_EQ(decode(f, fb), DecodeError::none);
  EXPECT_EQ(fb.actuator, 3);
  EXPECT_EQ(fb.position_counts, -123456);
  EXPECT_EQ(fb.tick, 0x2345);
  EXPECT_EQ(fb.status, 0x05);
}

TEST(Codec, CommandLayout) {
  // p = struct.pack("<iHB", 2000000, 0xFFFF, 0x01); actuator 32 -> 0x220
  const Frame f = encode(Command{32, 2000000, 0xFFFF, command_flags::enable});
  expect_payload(f, 0x220, {0x80, 0x84, 0x1E, 0x00, 0xFF, 0xFF, 0x01, 0xA4});
  Command c;
  ASSERT_EQ(decode(f, c), DecodeError::none);
  EXPECT_EQ(c.actuator, 32);
  EXPECT_EQ(c.setpoint_counts, 2000000);
  EXPECT_EQ(c.flags, command_flags::enable);
}

TEST(Codec, CommandWithUndefinedFlagIsRefused) {
  Frame f = encode(Command{1, 0, 0, 0x04});
  Command c;
  EXPECT_EQ(decode(f, c), DecodeError::reserved_bits);
  f = encode(Command{1, 0, 0, command_flags::estop | command_flags::hold});
  EXPECT_EQ(decode(f, c), DecodeError::none);
}

TEST(Codec, ResponseLayout) {
  // p = struct.pack("<fHB", -9.80665, 7, 0x01); channel 64 -> 0x2C0
  const Frame f = encode(Response{64, -9.80665F, 7, response_status::valid});
  expect_payload(f, 0x2C0, {0x0A, 0xE8, 0x1C, 0xC1, 0x07, 0x00, 0x01, 0x37});
  Response r;
  ASSERT_EQ(decode(f, r), DecodeError::none);
  EXPECT_EQ(r.channel, 64);
  EXPECT_EQ(r.value, -9.80665F);
  EXPECT_EQ(r.tick, 7);
}

TEST(Codec, HeartbeatLayout) {
  expect_payload(encode(Heartbeat{7, 0x05}), 0x707, {0x05});
  expect_payload(encode(Heartbeat{daq_node, 0x7F}), 0x740, {0x7F});
  expect_payload(encode(Heartbeat{host_node, 0x00}), 0x77F, {0x00});
  Heartbeat h;
  ASSERT_EQ(decode(encode(Heartbeat{host_node, 0x04}), h), DecodeError::none);
  EXPECT_EQ(h.node, host_node);
  EXPECT_EQ(h.state, 0x04);
}

TEST(Codec, EveryFlippedBitOfACrcFrameIsCaught) {
  const Frame good = encode(Feedback{1, 424242, 99, 0x01});
  Feedback fb;
  DecodeCounters counters;
  for (int bit = 0; bit < 64; ++bit) {
    Frame bad = good;
    bad.data[bit / 8] = static_cast<std::uint8_t>(bad.data[bit / 8] ^ (1U << (bit % 8)));
    EXPECT_FALSE(counters.ok(decode(bad, fb))) << "bit " << bit;
  }
  EXPECT_EQ(counters[DecodeError::bad_crc], 64U);
  EXPECT_TRUE(counters.ok(decode(good, fb)));
  EXPECT_EQ(counters.errors(), 64U);
}

TEST(Codec, WrongIdAndLengthAreValuesNotExceptions) {
  Feedback fb;
  Response r;
  Sync s;
  Heartbeat h;
  const Frame cmd = encode(Command{1, 5, 5, 0});
  EXPECT_EQ(decode(cmd, fb), DecodeError::wrong_id);
  EXPECT_EQ(decode(cmd, r), DecodeError::wrong_id);
  Frame short_fb = encode(Feedback{1, 5, 5, 0});
  short_fb.dlc = 7;
  EXPECT_EQ(decode(short_fb, fb), DecodeError::wrong_dlc);
  Frame long_sync = encode(Sync{1});
  long_sync.dlc = 8;
  EXPECT_EQ(decode(long_sync, s), DecodeError::wrong_dlc);
  Frame hb = encode(Heartbeat{1, 5});
  hb.dlc = 0;
  EXPECT_EQ(decode(hb, h), DecodeError::wrong_dlc);
}

TEST(Codec, ClassifyCoversEveryIdentifierOfProtocol) {
  int sync = 0, emcy = 0, fb = 0, cmd = 0, rsp = 0, hb = 0;
  for (std::uint32_t id = 0; id <= max_standard_id; ++id) {
    const FrameClass c = classify(id);
    switch (c.kind) {
      case FrameKind::sync: ++sync; break;
      case FrameKind::emcy: ++emcy; EXPECT_EQ(id, 0x080U + c.node); break;
      case FrameKind::feedback: ++fb; EXPECT_EQ(id, 0x180U + c.node); break;
      case FrameKind::command: ++cmd; EXPECT_EQ(id, 0x200U + c.node); break;
      case FrameKind::response: ++rsp; EXPECT_EQ(id, 0x280U + c.node); break;
      case FrameKind::heartbeat: ++hb; EXPECT_EQ(id, 0x700U + c.node); break;
      case FrameKind::unknown: break;
    }
  }
  EXPECT_EQ(sync, 1);
  EXPECT_EQ(emcy, 32);
  EXPECT_EQ(fb, 32);
  EXPECT_EQ(cmd, 32);
  EXPECT_EQ(rsp, 64);
  EXPECT_EQ(hb, 34);  // 32 actuators, DAQ 0x40, host 0x7F
  EXPECT_EQ(classify(0x181).node, 1);
  EXPECT_EQ(classify(0x2C0).node, 64);
  EXPECT_EQ(classify(0x2C1).kind, FrameKind::unknown);
  EXPECT_EQ(classify(0x221).kind, FrameKind::unknown);
  EXPECT_EQ(classify(0x740).node, daq_node);
  EXPECT_EQ(classify(0x741).kind, FrameKind::unknown);
}

TEST(Codec, RandomRoundTrips) {
  std::mt19937 rng(11);
  for (int i = 0; i < 1000; ++i) {
    const Command c{static_cast<std::uint8_t>(1 + rng() % 32), static_cast<std::int32_t>(rng()),
                    static_cast<std::uint16_t>(rng()), static_cast<std::uint8_t>(rng() & command_flags::defined)};
    Command d;
    ASSERT_EQ(decode(encode(c), d), DecodeError::none);
    EXPECT_EQ(d.actuator, c.actuator);
    EXPECT_EQ(d.setpoint_counts, c.setpoint_counts);
    EXPECT_EQ(d.tick, c.tick);
    EXPECT_EQ(d.flags, c.flags);
  }
}

TEST(Tick, LowBitsMatchTheU32Tick) {
  EXPECT_TRUE(tick_matches(0x0000, 0x10000));
  EXPECT_TRUE(tick_matches(0x2345, 0x12345));
  EXPECT_FALSE(tick_matches(0x2344, 0x12345));
  EXPECT_EQ(tick_low(0xFFFFFFFFU), 0xFFFF);
}

TEST(Tick, ExpandFindsTheNearestTick) {
  EXPECT_EQ(expand_tick(0x2345, 0x12345), 0x12345U);
  EXPECT_EQ(expand_tick(0xFFFF, 0x10000), 0xFFFFU);     // one tick late across the wrap
  EXPECT_EQ(expand_tick(0x0001, 0x1FFFF), 0x20001U);    // two ticks ahead across the wrap
  EXPECT_EQ(expand_tick(0xFFFF, 0), 0xFFFFFFFFU);       // before tick 0: modulo 2^32
  EXPECT_EQ(expand_tick(0x8000, 0), 0xFFFF8000U);       // -32768 is the far edge
  EXPECT_EQ(expand_tick(0x7FFF, 0), 0x7FFFU);
}
