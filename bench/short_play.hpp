#pragma once
// The tangent a rig can measure at one event (issue 16): play only the stretch, with a lead-in of
// the drive before it, ramped in from rest as the daemon ramps in (a raised cosine from the hold
// position 0 to the lead-in's first sample), and difference two such plays. The plant's memory is
// short, so the short play's response on the stretch is nearly the full play's, at a few seconds
// of rig time instead of a whole record per Krylov vector.

#include "rigdrive/control/rig.hpp"
#include "rigdrive/control/short_play.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <utility>

namespace rigdrive::bench {

// The library's short play (control/short_play.hpp) in the bench's rows: the lead-in from `first`
// (before the record: clamped at 0, the lead-in shortened) up to the stretch [from, last) (last
// clamped at the record's end); the response on [max(0, first), last). `seconds` counts the rig
// time, ramp included. A play from the record's start (first <= 0) is not ramped in: it begins as
// the full play begins, so its response is the full play's exactly; a ramp there would put the
// plant in another state at the record's first sample.
inline Eigen::MatrixXd short_play(control::Rig& rig, const signal::TimeHistory& drive, Eigen::Index first, Eigen::Index from,
                                  Eigen::Index last, Eigen::Index ramp, double* seconds) {
  const Eigen::Index lo = std::max<Eigen::Index>(0, first);
  const control::ShortPlay p = control::short_play(
      rig, drive, {.first = from, .last = std::min(drive.samples(), last), .lead_in = from - lo, .ramp = first <= 0 ? 0 : ramp});
  if (seconds) *seconds += p.seconds;
  return p.response.data();
}

// Raised-cosine mask: 0 before `from`, rising over `edge` samples to 1, 1 up to `to`, 0 after.
inline Eigen::VectorXd window_mask(Eigen::Index samples, Eigen::Index from, Eigen::Index to, Eigen::Index edge) {
  Eigen::VectorXd m = Eigen::VectorXd::Zero(samples);
  for (Eigen::Index t = std::max<Eigen::Index>(0, from); t < std::min(samples, to); ++t) {
    const Eigen::Index in = t - from;
    m[t] = in >= edge ? 1.0 : 0.5 * (1.0 - std::cos(std::numbers::pi * static_cast<double>(in + 1) / static_cast<double>(edge + 1)));
  }
  return m;
}

// How a rig's probe plays are made: the error counted from `back_s` before the stretch stage's
// first horizon (that horizon itself would count nothing), lead-in and ramp [s], the step as a share of the drive's RMS
// on the probed stretch, central differences (two plays per vector instead of one plus a base),
// and measurement noise on each response sample, as a share of that channel's RMS (0: none, as
// the offline rig adds none).
struct ShortProbe {
  double back_s = 0.5, lead_s = 1.0, ramp_s = 0.25, rel_step = 0.01, noise = 0.0;
  bool central = false;
};

// max over channels of |a - b| / |target| on rows [from, to) (an m_i on the stretch).
inline double stretch_m(const Eigen::MatrixXd& target, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index from, Eigen::Index to) {
  const Eigen::MatrixXd e = a.middleRows(from, to - from) - b.middleRows(from, to - from);
  return (e.colwise().norm().array() / target.middleRows(from, to - from).colwise().norm().array()).maxCoeff();
}

// Measurement 1 of the question: how well short plays with lead-in L reproduce, on the stretch
// [from, to) s, the full play's response (max m_i there) and its finite difference along du (the
// tangent a probe measures, relative error on the stretch), at each listed drive. du: a direction
// in the drive, masked to the stretch; its step `rel_step` of the drive's RMS there. Also the
// finite step's own error: the full-play difference at rel_step against one at 1e-6.
inline void print_short_play_check(control::Rig& rig, const signal::TimeHistory& target, const char* const* names,
                                   const signal::TimeHistory* const* drives, int count, const Eigen::MatrixXd& du_raw, double from_s,
                                   double to_s, const double* leads, int lead_count, double ramp_s, double rel_step) {
  const double fs = target.sample_rate();
  const auto a = static_cast<Eigen::Index>(from_s * fs), b = static_cast<Eigen::Index>(to_s * fs);
  const auto ramp = static_cast<Eigen::Index>(std::lround(ramp_s * fs));
  const Eigen::MatrixXd du = window_mask(target.samples(), a, b, static_cast<Eigen::Index>(0.05 * fs)).asDiagonal() * du_raw;
  std::printf("short plays of the stretch %.2f-%.2f s from rest (ramp %.2f s), against the full play:\n", from_s, to_s, ramp_s);
  for (int i = 0; i < count; ++i) {
    const signal::TimeHistory& d = *drives[i];
    const double step = rel_step * d.data().middleRows(a, b - a).norm() / du.middleRows(a, b - a).norm();
    const Eigen::MatrixXd y = rig.play(d).data();
    signal::TimeHistory dp = d, dt = d;
    dp.data() += step * du;
    dt.data() += 1e-6 * d.data().norm() / du.norm() * du;
    const Eigen::MatrixXd jv = (rig.play(dp).data() - y) / step;
    const Eigen::MatrixXd jt = (rig.play(dt).data() - y) / (1e-6 * d.data().norm() / du.norm());
    const auto rel = [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& ref, Eigen::Index from) {
      return (x - ref.middleRows(from, b - from)).norm() / ref.middleRows(from, b - from).norm();
    };
    std::printf("  at the %-12s step %.1f %% of its rms: full-play difference vs the 1e-6 tangent %.3f (rel., on the stretch)\n", names[i],
                100 * rel_step, rel(jv.middleRows(a, b - a), jt, a));
    for (int l = 0; l < lead_count; ++l) {
      const Eigen::Index first = a - static_cast<Eigen::Index>(std::lround(leads[l] * fs));
      double secs = 0;
      const Eigen::MatrixXd ys = short_play(rig, d, first, a, b, ramp, &secs);
      const Eigen::MatrixXd ysp = short_play(rig, dp, first, a, b, ramp, &secs);
      const Eigen::MatrixXd js = ((ysp - ys) / step).bottomRows(b - a);
      std::printf("    lead-in %.1f s (%.2f s a play): response max m_i on the stretch %.4f; its difference vs the full play's %.3f, vs the "
                  "1e-6 tangent %.3f\n",
                  leads[l], 0.5 * secs, stretch_m(target.data().middleRows(a, b - a), ys.bottomRows(b - a), y.middleRows(a, b - a), 0, b - a),
                  rel(js, jv, a), rel(js, jt, a));
    }
  }
}

// Gaussian noise of `share` of each channel's RMS `scale`, added to x.
inline void add_probe_noise(Eigen::MatrixXd& x, const Eigen::VectorXd& scale, double share, std::mt19937& rng) {
  if (share <= 0) return;
  std::normal_distribution<double> n(0.0, 1.0);
  for (Eigen::Index c = 0; c < x.cols(); ++c)
    for (Eigen::Index t = 0; t < x.rows(); ++t) x(t, c) += share * scale[c] * n(rng);
}

// A rig whose every answer carries measurement noise of `share` of each channel's rms `scale`
// (add_probe_noise): stretch-newton's short plays as a noisy rig would measure them.
class NoisyRig final : public control::Rig {
 public:
  NoisyRig(control::Rig& rig, Eigen::VectorXd scale, double share) : rig_(rig), scale_(std::move(scale)), share_(share) {}
  signal::TimeHistory play(const signal::TimeHistory& drive) override {
    signal::TimeHistory y = rig_.play(drive);
    add_probe_noise(y.data(), scale_, share_, rng_);
    return y;
  }
  Eigen::Index drive_channels() const override { return rig_.drive_channels(); }
  Eigen::Index response_channels() const override { return rig_.response_channels(); }
  double sample_rate() const override { return rig_.sample_rate(); }
  std::string describe() const override { return rig_.describe() + " with measurement noise"; }

 private:
  control::Rig& rig_;
  Eigen::VectorXd scale_;
  double share_;
  std::mt19937 rng_{17};
};

}  // namespace rigdrive::bench
