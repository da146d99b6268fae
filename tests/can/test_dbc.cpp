// Holds config/rig-protocol-v1.dbc and the codec to one layout: every message of the DBC is
// parsed here (BO_, SG_, SIG_VALTYPE_), frames are built with the codec from random field values,
// and each signal is extracted by the DBC's description alone (start bit, length, byte order,
// sign, scale, offset, float type) and compared with the field the codec was given.

#include "rigdrive/can/protocol.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace rigdrive::can;

namespace {

struct DbcSignal {
  std::string name;
  int start = 0;
  int length = 0;
  bool little_endian = true;
  bool is_signed = false;
  double scale = 1;
  double offset = 0;
  bool is_float = false;
};
struct DbcMessage {
  std::uint32_t id = 0;
  std::string name;
  int dlc = 0;
  std::vector<DbcSignal> signals;
};

std::map<std::uint32_t, DbcMessage> parse_dbc(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::map<std::uint32_t, DbcMessage> messages;
  DbcMessage* current = nullptr;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "BO_") {
      DbcMessage m;
      std::string name;
      ls >> m.id >> name >> m.dlc;
      if (!ls || name.empty() || name.back() != ':') {
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": bad BO_ line");
      }
      m.name = name.substr(0, name.size() - 1);
      current = &(messages[m.id] = m);
    } else if (tag == "SG_") {
      if (current == nullptr) throw std::runtime_error("SG_ before BO_ at line " + std::to_string(line_no));
      // SG_ name : start|length@order sign (scale,offset) [min|max] "unit" receivers
      DbcSignal s;
      std::string colon, layout, factors;
      ls >> s.name >> colon >> layout >> factors;
      char bar = 0, at = 0, order = 0, sign = 0;
      std::istringstream lay(layout);
      lay >> s.start >> bar >> s.length >> at >> order >> sign;
      if (colon != ":" || bar != '|' || at != '@' || (order != '0' && order != '1') ||
          (sign != '+' && sign != '-')) {
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": bad SG_ layout " + layout);
      }
      s.little_endian = order == '1';
      s.is_signed = sign == '-';
      char open = 0, comma = 0;
      std::istringstream fac(factors);
      fac >> open >> s.scale >> comma >> s.offset;
      if (open != '(' || comma != ',') throw std::runtime_error("bad SG_ factors " + factors);
      current->signals.push_back(s);
    } else if (tag == "SIG_VALTYPE_") {
      std::uint32_t id = 0;
      std::string name, colon;
      int type = 0;
      ls >> id >> name >> colon >> type;
      if (!ls) continue;  // the bare keyword in the NS_ list
      for (auto& s : messages.at(id).signals) {
        if (s.name == name) s.is_float = type == 1;
      }
    }
  }
  return messages;
}

// The signal's physical value, read from the frame by the DBC description only.
double dbc_value(const Frame& f, const DbcSignal& s) {
  EXPECT_TRUE(s.little_endian) << s.name << ": PROTOCOL.md is little-endian throughout";
  std::uint64_t payload = 0;
  for (int i = 0; i < 8; ++i) payload |= static_cast<std::uint64_t>(f.data[i]) << (8 * i);
  const std::uint64_t mask = s.length == 64 ? ~0ULL : ((1ULL << s.length) - 1);
  const std::uint64_t raw = (payload >> s.start) & mask;
  if (s.is_float) {
    EXPECT_EQ(s.length, 32);
    return std::bit_cast<float>(static_cast<std::uint32_t>(raw)) * s.scale + s.offset;
  }
  double value = static_cast<double>(raw);
  if (s.is_signed && (raw >> (s.length - 1)) != 0) value -= std::ldexp(1.0, s.length);
  return value * s.scale + s.offset;
}

double bit(unsigned byte, int b) { return static_cast<double>((byte >> b) & 1U); }
double bits(unsigned byte, int first, int count) {
  return static_cast<double>((byte >> first) & ((1U << count) - 1));
}

// The expected physical value of each named signal of a frame kind, from the codec's fields.
double expected_feedback_status(const std::string& name, std::uint8_t status, bool& known) {
  known = true;
  if (name == "enabled") return bit(status, 0);
  if (name == "fault") return bit(status, 1);
  if (name == "limit") return bit(status, 2);
  if (name == "interlock") return bit(status, 3);
  if (name == "bad_command") return bit(status, 4);
  if (name == "status_reserved") return bits(status, 5, 3);
  known = false;
  return 0;
}

std::string dbc_path() { return std::string(RIGDRIVE_TEST_SCRIPTS_DIR) + "/../../config/rig-protocol-v1.dbc"; }

}  // namespace

TEST(DbcFile, HasEveryIdentifierOfTheProtocolOnce) {
  const auto messages = parse_dbc(dbc_path());
  std::set<std::uint32_t> protocol_ids;
  for (std::uint32_t id = 0; id <= max_standard_id; ++id) {
    if (classify(id).kind != FrameKind::unknown) protocol_ids.insert(id);
  }
  std::set<std::uint32_t> dbc_ids;
  for (const auto& [id, m] : messages) dbc_ids.insert(id);
  EXPECT_EQ(dbc_ids, protocol_ids);
  EXPECT_EQ(messages.size(), 195U);
}

TEST(DbcFile, SignalsCoverEachPayloadBitExactlyOnce) {
  for (const auto& [id, m] : parse_dbc(dbc_path())) {
    std::vector<int> covered(64, 0);
    for (const auto& s : m.signals) {
      for (int b = s.start; b < s.start + s.length; ++b) ASSERT_LT(b, 64) << m.name << "." << s.name;
      for (int b = s.start; b < s.start + s.length; ++b) ++covered[b];
    }
    for (int b = 0; b < 64; ++b) {
      EXPECT_EQ(covered[b], b < 8 * m.dlc ? 1 : 0) << m.name << " bit " << b;
    }
  }
}

TEST(DbcFile, EverySignalDecodesWhatTheCodecEncoded) {
  const auto messages = parse_dbc(dbc_path());
  std::mt19937 rng(2005);
  const auto u8 = [&] { return static_cast<std::uint8_t>(rng()); };
  const auto u16 = [&] { return static_cast<std::uint16_t>(rng()); };
  int checked = 0;
  for (int round = 0; round < 20; ++round) {
    for (const auto& [id, m] : messages) {
      const FrameClass c = classify(id);
      Frame f;
      std::map<std::string, double> expected;
      switch (c.kind) {
        case FrameKind::sync: {
          const Sync s{static_cast<std::uint32_t>(rng())};
          f = encode(s);
          expected["tick"] = s.tick;
          break;
        }
        case FrameKind::emcy: {
          const Emcy e{c.node, u16(), u8(), static_cast<std::uint32_t>(rng())};
          f = encode(e);
          expected = {{"error_code", e.error_code}, {"reserved", 0}, {"tick", e.tick}};
          for (const char* n : {"enabled", "fault", "limit", "interlock", "bad_command", "status_reserved"}) {
            bool known = false;
            expected[n] = expected_feedback_status(n, e.status, known);
          }
          break;
        }
        case FrameKind::feedback: {
          const Feedback fb{c.node, static_cast<std::int32_t>(rng()), u16(), u8()};
          f = encode(fb);
          expected = {{"position", fb.position_counts * 1e-6}, {"tick", fb.tick}, {"crc", f.data[7]}};
          for (const char* n : {"enabled", "fault", "limit", "interlock", "bad_command", "status_reserved"}) {
            bool known = false;
            expected[n] = expected_feedback_status(n, fb.status, known);
          }
          break;
        }
        case FrameKind::command: {
          const Command cmd{c.node, static_cast<std::int32_t>(rng()), u16(), u8()};
          f = encode(cmd);
          expected = {{"setpoint", cmd.setpoint_counts * 1e-6}, {"tick", cmd.tick},
                      {"enable", bit(cmd.flags, 0)}, {"hold", bit(cmd.flags, 1)},
                      {"flags_reserved", bits(cmd.flags, 2, 5)}, {"estop", bit(cmd.flags, 7)},
                      {"crc", f.data[7]}};
          break;
        }
        case FrameKind::response: {
          const Response r{c.node, std::ldexp(static_cast<float>(rng() % 2000000) - 1e6F, -10), u16(), u8()};
          f = encode(r);
          expected = {{"value", r.value}, {"tick", r.tick}, {"valid", bit(r.status, 0)},
                      {"overrange", bit(r.status, 1)}, {"status_reserved", bits(r.status, 2, 6)},
                      {"crc", f.data[7]}};
          break;
        }
        case FrameKind::heartbeat: {
          const Heartbeat h{c.node, u8()};
          f = encode(h);
          expected["state"] = h.state;
          break;
        }
        case FrameKind::unknown: FAIL() << "DBC message " << m.name << " has no protocol identifier";
      }
      ASSERT_EQ(f.id, id);
      ASSERT_EQ(f.dlc, m.dlc) << m.name;
      ASSERT_EQ(m.signals.size(), expected.size()) << m.name << ": signal set differs from the codec's fields";
      for (const auto& s : m.signals) {
        const auto it = expected.find(s.name);
        ASSERT_NE(it, expected.end()) << m.name << " has signal " << s.name << " the codec does not know";
        EXPECT_NEAR(dbc_value(f, s), it->second, 1e-9 * (1 + std::abs(it->second))) << m.name << "." << s.name;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 20 * 1000);
}
