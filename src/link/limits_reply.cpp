#include "rigdrive/link/limits_reply.hpp"

#include "rigdrive/link/control_protocol.hpp"

#include <charconv>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace rigdrive::link {

namespace {

std::string exact(double x) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : "nan";
}

std::string encode_name(const std::string& name) {
  std::string out;
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c <= 0x20 || c >= 0x7F || c == ',' || c == '%' || c == '=') {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      out += hex;
    } else {
      out += ch;
    }
  }
  return out;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::string decode_name(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%' && i + 2 < text.size() && hex_digit(text[i + 1]) >= 0 && hex_digit(text[i + 2]) >= 0) {
      out += static_cast<char>(hex_digit(text[i + 1]) * 16 + hex_digit(text[i + 2]));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

[[noreturn]] void bad(const std::string& line, const std::string& what) {
  throw std::runtime_error("rigdrived's limits reply " + what + ": '" + line.substr(0, 200) + "'");
}

double number(const std::string& text, const std::string& line) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) bad(line, "has '" + text + "' where a number belongs");
  return v;
}

}  // namespace

std::string limits_reply(const rig::RigConfig& rig) {
  std::string out = "limits rate_hz=" + exact(rig.sample_rate_hz) + " ramp_in_s=" + exact(rig.ramp_in_s) +
                    " ramp_out_s=" + exact(rig.ramp_out_s);
  for (const rig::ActuatorConfig& a : rig.actuators) {
    out += " actuator=" + encode_name(a.name) + "," + std::to_string(a.node) + "," + exact(a.stroke_min_m) + "," +
           exact(a.stroke_max_m) + "," + exact(a.max_velocity_m_s) + "," + exact(a.max_acceleration_m_s2) + "," +
           exact(a.hold_position_m);
  }
  return out;
}

rig::RigConfig parse_limits_reply(const std::string& line) {
  if (line.rfind("limits ", 0) != 0) bad(line, "does not start with 'limits'");
  rig::RigConfig rig;
  rig.responses.clear();
  bool rate = false;
  for (const auto& [key, value] : parse_fields(line.substr(7))) {
    if (key == "rate_hz") {
      rig.sample_rate_hz = number(value, line);
      rate = true;
    } else if (key == "ramp_in_s") {
      rig.ramp_in_s = number(value, line);
    } else if (key == "ramp_out_s") {
      rig.ramp_out_s = number(value, line);
    } else if (key == "actuator") {
      std::vector<std::string> part;
      std::stringstream in(value);
      for (std::string p; std::getline(in, p, ',');) part.push_back(p);
      if (part.size() != 7) bad(line, "has an actuator of " + std::to_string(part.size()) + " fields, not 7");
      rig::ActuatorConfig a;
      a.name = decode_name(part[0]);
      a.node = static_cast<std::uint8_t>(number(part[1], line));
      a.stroke_min_m = number(part[2], line);
      a.stroke_max_m = number(part[3], line);
      a.max_velocity_m_s = number(part[4], line);
      a.max_acceleration_m_s2 = number(part[5], line);
      a.hold_position_m = number(part[6], line);
      rig.actuators.push_back(a);
    }
  }
  if (!rate || rig.actuators.empty()) bad(line, "names no rate or no actuator");
  return rig;
}

}  // namespace rigdrive::link
