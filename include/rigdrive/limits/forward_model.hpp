#pragma once
// The rig's forward model: a causal MIMO FIR H(i), i = 0..K, from n drive channels to m response
// channels,
//
//     y(k) = sum_{i=0}^{K} H(i) c(k - i),     c = 0 before the record (the rig starts at rest).
//
// It is identified with the inverse model's least-squares machinery (sysid/identify.hpp) with
// the roles swapped: the response is what the FIR produces, the drive what it reads, and the lags
// run 0..K only, so the model is causal as the rig is. Channel normalization, regularizers, GCV
// and the held-out fit all come with it.

#include "rigdrive/signal/time_history.hpp"
#include "rigdrive/sysid/identify.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"

#include <Eigen/Core>

#include <vector>

namespace rigdrive::limits {

class ForwardModel {
 public:
  ForwardModel() = default;
  // `taps[i]` is H(i), responses x drives (m x n), i = 0..K. Throws std::invalid_argument when
  // the taps are empty, of unequal shape, or not finite.
  ForwardModel(std::vector<Eigen::MatrixXd> taps, double sample_rate_hz);
  // From an FIR identified with swapped roles (its "drives" are our responses): kmin must be 0.
  explicit ForwardModel(sysid::InverseFir swapped);

  int taps() const { return fir_.taps(); }  // K + 1
  int max_lag() const { return fir_.kmax(); }  // K
  Eigen::Index drives() const { return fir_.responses(); }     // n
  Eigen::Index responses() const { return fir_.drives(); }     // m
  double sample_rate() const { return fir_.sample_rate(); }
  // H(i), m x n, in response unit per drive unit. Throws outside 0..K.
  const Eigen::MatrixXd& tap(int lag) const { return fir_.tap(lag); }

  // The predicted response y = H * c (same length and rate, n channels in, m out).
  signal::TimeHistory apply(const signal::TimeHistory& drive) const;
  Eigen::MatrixXd apply(const Eigen::Ref<const Eigen::MatrixXd>& drive_samples) const;

  // The FIR itself, roles swapped (its "responses" are our drives): what the control part's
  // Gauss-Newton strategy takes (control/forward_composite.hpp), since control may not include limits.
  const sysid::InverseFir& fir() const { return fir_; }

  const std::vector<signal::ChannelInfo>& drive_channels() const { return fir_.response_channels(); }
  const std::vector<signal::ChannelInfo>& response_channels() const { return fir_.drive_channels(); }
  void set_channels(std::vector<signal::ChannelInfo> drives, std::vector<signal::ChannelInfo> responses);

 private:
  sysid::InverseFir fir_;  // responses x drives taps at lags 0..K: apply() is H * c as it stands
};

struct ForwardOptions {
  int max_lag = 200;                  // K: taps 0..K (204.8 Hz: ~1 s of memory)
  sysid::Regularizer regularizer;     // on the normalized problem, as in sysid
  double gamma = 0.0;
  bool auto_gamma = false;
  double holdout_fraction = 0.0;
};

struct ForwardIdentification {
  ForwardModel model;
  // The fit in the response's terms: train_mse etc. are per RESPONSE channel (sysid's report of
  // the swapped problem), in response unit^2.
  sysid::FitReport fit;
};

// Identifies H from a noise run (drive played, response recorded). Throws what
// sysid::identify_inverse_fir throws (std::invalid_argument naming the channel or sample,
// sysid::SingularSystemError).
ForwardIdentification identify_forward_fir(const signal::TimeHistory& drive, const signal::TimeHistory& response,
                                           const ForwardOptions& options);

}  // namespace rigdrive::limits
