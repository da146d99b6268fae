#include "rigdrive/signal/sample_rate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace rigdrive::signal {

namespace {

std::string g_text(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

double tolerance(const TimeHistory& h) { return std::max(kRateRoundoff, h.rate_precision()); }

}  // namespace

bool same_rate(const TimeHistory& history, double rate_hz) {
  return std::fabs(history.sample_rate() - rate_hz) <= tolerance(history) * std::max(history.sample_rate(), rate_hz);
}

bool same_rate(const TimeHistory& a, const TimeHistory& b) {
  const double tol = std::max(kRateRoundoff, a.rate_precision() + b.rate_precision());
  return std::fabs(a.sample_rate() - b.sample_rate()) <= tol * std::max(a.sample_rate(), b.sample_rate());
}

std::pair<std::string, std::string> texts_apart(double a, double b, int min_digits) {
  for (int d = std::clamp(min_digits, 1, 17); d <= 17; ++d) {
    std::string sa = g_text(a, d), sb = g_text(b, d);
    if (sa != sb) return {sa, sb};
    if (std::strtod(sa.c_str(), nullptr) == a && std::strtod(sb.c_str(), nullptr) == b) return {sa, sb};
  }
  return {g_text(a, 17), g_text(b, 17)};
}

std::string describe_rates(const TimeHistory& history, double rate_hz, const std::string& against) {
  const auto [mine, theirs] = texts_apart(history.sample_rate(), rate_hz);
  std::string out = mine + " Hz";
  if (history.rate_precision() > kRateRoundoff) {
    out += " (+-" + g_text(history.rate_precision() * history.sample_rate(), 2) +
           " Hz, the digits of its file's DELTA_T)";
  }
  return out + " against " + against + " " + theirs + " Hz";
}

void take_rate(TimeHistory& history, double rate_hz, const std::string& what, const std::string& against) {
  if (!same_rate(history, rate_hz)) {
    throw std::invalid_argument(what + " runs at " + describe_rates(history, rate_hz, against));
  }
  history.set_sample_rate(rate_hz);
}

}  // namespace rigdrive::signal
