#pragma once
// Time alignment of two records of the same channels: an achieved response comes back from the
// rig or another tool shifted against its desired one (recorder start, filters, a pre-trigger),
// and every figure that compares them sample by sample (m_i, correlation) is wrong by the shift.

#include <Eigen/Core>

namespace rigdrive::signal {

struct Alignment {
  Eigen::Index lag = 0;        // achieved(k + lag) lines up with desired(k); > 0: achieved is late
  double correlation = 0.0;    // mean over channels of the normalized cross-correlation at lag
  Eigen::Index desired_first = 0, achieved_first = 0, samples = 0;  // the overlap compared
};

// The lag in [-max_lag, max_lag] that maximizes the summed cross-correlation of the channels
// (means removed), each lag normalized by the energy of the samples that overlap at it, found by
// FFT over every lag in the window; ties go to the smaller |lag|. A lag that leaves less than
// half the shorter record overlapping is never chosen. Throws on empty records, a negative
// max_lag or mismatched channel counts.
Alignment align(const Eigen::Ref<const Eigen::MatrixXd>& desired, const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                Eigen::Index max_lag);

}  // namespace rigdrive::signal
