#include "rigdrive/signal/excitation.hpp"

#include "rigdrive/signal/fft.hpp"
#include "rigdrive/signal/window.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

namespace rigdrive::signal {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("excitation: " + what); }

double log_log_interpolate(const std::vector<std::pair<double, double>>& table, double f) {
  if (f <= table.front().first) return table.front().second;
  if (f >= table.back().first) return table.back().second;
  std::size_t k = 1;
  while (table[k].first < f) ++k;
  const auto [f0, p0] = table[k - 1];
  const auto [f1, p1] = table[k];
  if (p0 <= 0.0 || p1 <= 0.0 || f0 <= 0.0) {  // log-log impossible: fall back to linear
    return p0 + (p1 - p0) * (f - f0) / (f1 - f0);
  }
  const double t = std::log(f / f0) / std::log(f1 / f0);
  return std::exp(std::log(p0) + t * (std::log(p1) - std::log(p0)));
}

// Uniform in [0, 1) from the top 53 bits of the engine: portable, unlike std::uniform_real_distribution.
double unit_uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

void validate(const ExcitationSpec& s) {
  if (s.channels < 1 || s.channels > 1024) bad("channel count must be 1..1024, got " + std::to_string(s.channels));
  if (!(s.sample_rate_hz > 0.0) || !std::isfinite(s.sample_rate_hz)) bad("sample rate must be positive");
  if (!(s.duration_s > 0.0) || !std::isfinite(s.duration_s)) bad("duration must be positive");
  const double samples = s.duration_s * s.sample_rate_hz;
  if (samples < 16) bad("duration x rate gives fewer than 16 samples");
  if (samples > 2e8) bad("duration x rate gives more than 2e8 samples per channel");
  const double nyquist = s.sample_rate_hz / 2.0;
  if (!(s.f_low_hz >= 0.0)) bad("f_low must be >= 0 Hz");
  if (!(s.f_high_hz > s.f_low_hz)) bad("f_high must be above f_low");
  if (s.f_high_hz > nyquist) {
    bad("f_high " + std::to_string(s.f_high_hz) + " Hz is above the Nyquist frequency " + std::to_string(nyquist) + " Hz");
  }
  if ((s.shape == ExcitationShape::FlatVelocity || s.shape == ExcitationShape::FlatAcceleration) && !(s.corner_hz > 0.0)) {
    bad("corner frequency must be positive");
  }
  if (s.shape == ExcitationShape::UserPsd) {
    if (s.user_psd.size() < 2) bad("a user PSD needs at least two (frequency, PSD) points");
    for (std::size_t k = 0; k < s.user_psd.size(); ++k) {
      const auto [f, p] = s.user_psd[k];
      if (!std::isfinite(f) || !std::isfinite(p) || p < 0.0) bad("user PSD point " + std::to_string(k + 1) + " is not a finite, non-negative value");
      if (k > 0 && !(f > s.user_psd[k - 1].first)) bad("user PSD frequencies must increase (point " + std::to_string(k + 1) + ")");
    }
  }
  if (!(s.start_level >= 0.0) || !(s.end_level >= 0.0) || !std::isfinite(s.start_level) || !std::isfinite(s.end_level)) {
    bad("levels must be finite and >= 0");
  }
  if (s.start_level == 0.0 && s.end_level == 0.0) bad("start and end level are both zero");
  if (!(s.taper_s >= 0.0) || s.taper_s * 2.0 > s.duration_s) bad("taper must be >= 0 and at most half the duration");
  if (!s.names.empty() && static_cast<Eigen::Index>(s.names.size()) != s.channels) {
    bad(std::to_string(s.names.size()) + " names given for " + std::to_string(s.channels) + " channels");
  }
}

double excitation_shape(const ExcitationSpec& s, double f) {
  if (f < s.f_low_hz || f > s.f_high_hz || f <= 0.0) return 0.0;
  switch (s.shape) {
    case ExcitationShape::FlatDisplacement: return 1.0;
    case ExcitationShape::FlatVelocity: return f <= s.corner_hz ? 1.0 : std::pow(s.corner_hz / f, 2);
    case ExcitationShape::FlatAcceleration: return f <= s.corner_hz ? 1.0 : std::pow(s.corner_hz / f, 4);
    case ExcitationShape::UserPsd: return log_log_interpolate(s.user_psd, f);
  }
  return 0.0;
}

TimeHistory generate_excitation(const ExcitationSpec& spec) {
  validate(spec);
  const auto samples = static_cast<Eigen::Index>(std::llround(spec.duration_s * spec.sample_rate_hz));
  const Eigen::Index nfft = fast_fft_size(samples);
  const Eigen::Index lines = nfft / 2 + 1;
  const double df = spec.sample_rate_hz / static_cast<double>(nfft);

  Eigen::VectorXd magnitude(lines);
  for (Eigen::Index k = 0; k < lines; ++k) magnitude[k] = std::sqrt(excitation_shape(spec, static_cast<double>(k) * df));
  if (magnitude.squaredNorm() == 0.0) bad("no spectral line falls inside the band; widen it or lengthen the record");

  std::vector<ChannelInfo> infos;
  for (Eigen::Index c = 0; c < spec.channels; ++c) {
    infos.push_back({spec.names.empty() ? "DRIVE" + std::to_string(c + 1) : spec.names[static_cast<std::size_t>(c)], spec.unit});
  }
  TimeHistory out(std::move(infos), spec.sample_rate_hz, samples);

  // Envelope: 3-sigma level rising linearly from start to end over the record.
  Eigen::VectorXd envelope(samples);
  for (Eigen::Index i = 0; i < samples; ++i) {
    const double t = samples > 1 ? static_cast<double>(i) / static_cast<double>(samples - 1) : 0.0;
    envelope[i] = (spec.start_level + t * (spec.end_level - spec.start_level)) / 3.0;
  }

  std::mt19937_64 rng(spec.seed);
  for (Eigen::Index c = 0; c < spec.channels; ++c) {
    Eigen::VectorXcd spectrum(lines);
    for (Eigen::Index k = 0; k < lines; ++k) {
      const double phase = 2.0 * std::numbers::pi * unit_uniform(rng);
      spectrum[k] = std::polar(magnitude[k], phase);
    }
    // A real signal needs real DC and (even nfft) Nyquist lines.
    spectrum[0] = spectrum[0].real();
    if (nfft % 2 == 0) spectrum[lines - 1] = std::abs(spectrum[lines - 1]);
    Eigen::VectorXd x = irfft(spectrum, nfft).head(samples);
    x.array() -= x.mean();
    const double r = std::sqrt(x.squaredNorm() / static_cast<double>(samples));
    out.channel(c) = x.cwiseProduct(envelope) / r;
  }
  apply_end_tapers(out.data(), static_cast<Eigen::Index>(std::llround(spec.taper_s * spec.sample_rate_hz)));
  return out;
}

ExcitationShape parse_excitation_shape(const std::string& name) {
  if (name == "displacement") return ExcitationShape::FlatDisplacement;
  if (name == "velocity") return ExcitationShape::FlatVelocity;
  if (name == "acceleration") return ExcitationShape::FlatAcceleration;
  if (name == "psd") return ExcitationShape::UserPsd;
  throw std::invalid_argument("unknown excitation shape '" + name + "' (use displacement, velocity, acceleration or psd)");
}

std::string to_string(ExcitationShape shape) {
  switch (shape) {
    case ExcitationShape::FlatDisplacement: return "displacement";
    case ExcitationShape::FlatVelocity: return "velocity";
    case ExcitationShape::FlatAcceleration: return "acceleration";
    case ExcitationShape::UserPsd: return "psd";
  }
  return "?";
}

std::vector<std::pair<double, double>> read_psd_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open PSD table");
  std::vector<std::pair<double, double>> table;
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    for (char& ch : line) {
      if (ch == ',' || ch == ';' || ch == '\t') ch = ' ';
    }
    std::istringstream fields(line);
    double f = 0.0, p = 0.0;
    std::string extra;
    if (!(fields >> f)) {
      if (line.find_first_not_of(' ') == std::string::npos) continue;  // blank line
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": expected 'frequency PSD'");
    }
    if (!(fields >> p) || (fields >> extra)) {
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": expected exactly two numbers, 'frequency PSD'");
    }
    table.emplace_back(f, p);
  }
  if (table.size() < 2) throw std::runtime_error(path + ": a PSD table needs at least two lines");
  return table;
}

}  // namespace rigdrive::signal
