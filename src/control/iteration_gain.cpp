#include "rigdrive/control/iteration_gain.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rigdrive::control {

namespace {

// Samples x segments: windows centred every hop samples (the first at sample 0, the last at or
// past the end), each rising as sin^2 from its left neighbour's centre and falling as cos^2 to its
// right neighbour's, so every row sums to one.
Eigen::MatrixXd segment_windows(Eigen::Index samples, double segment_s, double fs) {
  const auto hop = static_cast<Eigen::Index>(std::llround(segment_s * fs / 2.0));
  if (segment_s <= 0.0 || hop < 1 || samples <= 2 * hop) return Eigen::MatrixXd::Ones(samples, 1);
  const Eigen::Index count = (samples + hop - 1) / hop + 1;  // centres at 0, hop, 2 hop, ... past the end
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(samples, count);
  for (Eigen::Index t = 0; t < samples; ++t) {
    const Eigen::Index k = t / hop;  // t lies between centres k and k + 1
    const double x = static_cast<double>(t - k * hop) / static_cast<double>(hop);
    const double rise = std::sin(std::numbers::pi * x / 2.0);
    w(t, k) = 1.0 - rise * rise;
    w(t, k + 1) = rise * rise;
  }
  return w;
}

}  // namespace

IterationGain::IterationGain(GainSchedule schedule, Eigen::Index samples, Eigen::Index channels, double sample_rate_hz)
    : schedule_(std::move(schedule)), sample_rate_hz_(sample_rate_hz) {
  const auto& edges = schedule_.band_edges_hz;
  if (!(schedule_.initial > 0.0) || !(schedule_.max >= schedule_.initial) || !(schedule_.grow >= 1.0) ||
      !(schedule_.shrink > 0.0 && schedule_.shrink < 1.0) || !(schedule_.min > 0.0 && schedule_.min < schedule_.initial)) {
    throw std::invalid_argument("iteration gain: need 0 < min < initial <= max, grow >= 1 and 0 < shrink < 1");
  }
  for (std::size_t b = 0; b < edges.size(); ++b) {
    const double lower = b == 0 ? 0.0 : edges[b - 1];
    if (!(edges[b] - lower > schedule_.transition_hz) || !(edges[b] + schedule_.transition_hz < sample_rate_hz / 2.0)) {
      throw std::invalid_argument("iteration gain: band edges must rise by more than the transition (" +
                                  std::to_string(schedule_.transition_hz) + " Hz) and stay below half the rate; edge " +
                                  std::to_string(edges[b]) + " Hz does not");
    }
  }
  for (std::size_t b = 0; b <= edges.size(); ++b) {
    bands_.push_back({.f_low_hz = b == 0 ? 0.0 : edges[b - 1],
                      .f_high_hz = b == edges.size() ? 0.0 : edges[b],
                      .transition_hz = schedule_.transition_hz});
  }
  if (schedule_.segment_s < 0.0) throw std::invalid_argument("iteration gain: segment_s must be >= 0");
  windows_ = segment_windows(samples, schedule_.segment_s, sample_rate_hz);
  gains_ = Eigen::MatrixXd::Constant(bands() * segments(), channels, schedule_.initial);
}

Eigen::MatrixXd IterationGain::split(const Eigen::Ref<const Eigen::MatrixXd>& error) const {
  const Eigen::Index c = error.cols();
  Eigen::MatrixXd out(error.rows(), c * bands());
  if (bands() == 1) {
    out = error;
    return out;
  }
  for (Eigen::Index b = 0; b < bands(); ++b) {
    out.middleCols(b * c, c) = signal::band_pass(error, sample_rate_hz_, bands_[static_cast<std::size_t>(b)]);
  }
  return out;
}

Eigen::MatrixXd IterationGain::gained(const Eigen::Ref<const Eigen::MatrixXd>& error) const {
  if (error.cols() != gains_.cols()) throw std::invalid_argument("iteration gain: the error has the wrong channel count");
  if (error.rows() != windows_.rows()) throw std::invalid_argument("iteration gain: the error has the wrong length");
  const Eigen::MatrixXd parts = split(error);
  const Eigen::Index c = error.cols();
  // Per band, the gain of every sample: windows (samples x segments) times that band's gains.
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(error.rows(), c);
  for (Eigen::Index b = 0; b < bands(); ++b) {
    const Eigen::MatrixXd g = windows_ * gains_.middleRows(b * segments(), segments());
    out.array() += parts.middleCols(b * c, c).array() * g.array();
  }
  return out;
}

Eigen::MatrixXd IterationGain::cell_rms(const Eigen::Ref<const Eigen::MatrixXd>& x) const {
  const Eigen::MatrixXd parts = split(x);
  const Eigen::Index c = x.cols();
  const Eigen::VectorXd weight = windows_.colwise().sum().transpose().cwiseMax(1e-300);
  Eigen::MatrixXd out(bands() * segments(), c);
  for (Eigen::Index b = 0; b < bands(); ++b) {
    const Eigen::MatrixXd energy = windows_.transpose() * parts.middleCols(b * c, c).array().square().matrix();
    out.middleRows(b * segments(), segments()) = (energy.array().colwise() / weight.array()).sqrt().matrix();
  }
  return out;
}

void IterationGain::update(const Eigen::MatrixXd& before, const Eigen::MatrixXd& after, bool kept) {
  for (Eigen::Index r = 0; r < gains_.rows(); ++r) {
    for (Eigen::Index j = 0; j < gains_.cols(); ++j) {
      double& g = gains_(r, j);
      if (!kept || after(r, j) > before(r, j)) {
        g *= schedule_.shrink;
      } else {
        g = std::min(schedule_.max, g * schedule_.grow);
      }
    }
  }
}

bool IterationGain::exhausted() const { return (gains_.array() < schedule_.min).all(); }

}  // namespace rigdrive::control
