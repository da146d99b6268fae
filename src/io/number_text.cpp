#include "number_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace rigdrive::io::detail {

std::string_view trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

std::optional<double> parse_double(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.size() > 64) return std::nullopt;
  std::string text(s);
  for (char& c : text) {
    if (c == 'D' || c == 'd') c = 'E';
  }
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::optional<long long> parse_integer(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  long long value = 0;
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, value);
  if (ec == std::errc() && ptr == end) return value;
  // "2048.0": integral, and small enough that the double holds it exactly.
  const auto d = parse_double(s);
  if (d && std::isfinite(*d) && std::fabs(*d) < 9.0e15 && *d == std::floor(*d)) return static_cast<long long>(*d);
  return std::nullopt;
}

std::optional<double> last_digit_unit(std::string_view s) {
  s = trim(s);
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  int digits = 0, fraction = 0;
  bool point = false;
  for (; i < s.size(); ++i) {
    if (s[i] >= '0' && s[i] <= '9') {
      ++digits;
      if (point) ++fraction;
    } else if (s[i] == '.' && !point) {
      point = true;
    } else {
      break;
    }
  }
  if (digits == 0) return std::nullopt;
  long long exponent = 0;
  if (i < s.size()) {
    const char e = s[i];
    if (e != 'e' && e != 'E' && e != 'd' && e != 'D') return std::nullopt;
    const std::string_view rest = s.substr(i + 1);
    const char* begin = rest.data();
    if (!rest.empty() && rest.front() == '+') ++begin;
    const auto [ptr, ec] = std::from_chars(begin, rest.data() + rest.size(), exponent);
    if (ec != std::errc() || ptr != rest.data() + rest.size() || exponent < -400 || exponent > 400) return std::nullopt;
  }
  return std::pow(10.0, static_cast<double>(exponent - fraction));
}

std::string delta_t_text(double sample_rate_hz) {
  const double dt = 1.0 / sample_rate_hz;
  char buf[64];
  for (int digits = 6; digits <= 16; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*E", digits, dt);
    const auto back = parse_double(buf);
    if (back && 1.0 / *back == sample_rate_hz) return buf;
  }
  for (int digits = 6; digits < 16; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*E", digits, dt);
    if (parse_double(buf) == dt) return buf;
  }
  std::snprintf(buf, sizeof buf, "%.16E", dt);
  return buf;
}

std::string format_double(double x) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  if (ec != std::errc()) return "nan";
  return std::string(buf, ptr);
}

}  // namespace rigdrive::io::detail
