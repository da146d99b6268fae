#include "rigdrive/limits/forward_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rigdrive::limits {

namespace {

sysid::InverseFir checked(std::vector<Eigen::MatrixXd> taps, double fs) {
  if (taps.empty()) throw std::invalid_argument("limits: the forward model has no taps");
  for (std::size_t i = 0; i < taps.size(); ++i) {
    if (!taps[i].allFinite()) {
      throw std::invalid_argument("limits: forward model tap H(" + std::to_string(i) + ") is not finite (NaN or Inf)");
    }
  }
  return sysid::InverseFir(0, std::move(taps), fs);
}

}  // namespace

ForwardModel::ForwardModel(std::vector<Eigen::MatrixXd> taps, double sample_rate_hz)
    : fir_(checked(std::move(taps), sample_rate_hz)) {}

ForwardModel::ForwardModel(sysid::InverseFir swapped) : fir_(std::move(swapped)) {
  if (fir_.taps() == 0) throw std::invalid_argument("limits: the forward model has no taps");
  if (fir_.kmin() != 0) {
    throw std::invalid_argument("limits: a forward model is causal from lag 0, this FIR starts at lag " +
                                std::to_string(fir_.kmin()));
  }
  for (int i = 0; i < fir_.taps(); ++i) {
    if (!fir_.tap(i).allFinite()) {
      throw std::invalid_argument("limits: forward model tap H(" + std::to_string(i) + ") is not finite (NaN or Inf)");
    }
  }
}

signal::TimeHistory ForwardModel::apply(const signal::TimeHistory& drive) const { return fir_.apply(drive); }

Eigen::MatrixXd ForwardModel::apply(const Eigen::Ref<const Eigen::MatrixXd>& drive_samples) const {
  return fir_.apply(drive_samples);
}

void ForwardModel::set_channels(std::vector<signal::ChannelInfo> drives, std::vector<signal::ChannelInfo> responses) {
  fir_.response_channels() = std::move(drives);
  fir_.drive_channels() = std::move(responses);
}

ForwardIdentification identify_forward_fir(const signal::TimeHistory& drive, const signal::TimeHistory& response,
                                           const ForwardOptions& options) {
  if (options.max_lag < 0) {
    throw std::invalid_argument("limits: the forward model's last lag K must be >= 0, got " +
                                std::to_string(options.max_lag));
  }
  sysid::IdentifyOptions id;
  id.kmin = 0;
  id.kmax = options.max_lag;
  id.regularizer = options.regularizer;
  id.gamma = options.gamma;
  id.auto_gamma = options.auto_gamma;
  id.holdout_fraction = options.holdout_fraction;
  // Swapped: sysid's "drive" is what its FIR outputs (our response), its "response" what the FIR
  // reads (our drive). Its taps are then m x n, exactly H(i).
  sysid::Identification swapped = sysid::identify_inverse_fir(response, drive, id);
  return ForwardIdentification{ForwardModel(std::move(swapped.model)), std::move(swapped.fit)};
}

}  // namespace rigdrive::limits
