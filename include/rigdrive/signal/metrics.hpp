#pragma once
// The figures the paper judges every model and drive by, channel by channel.

#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Core>

namespace rigdrive::signal {

// Root mean square of each channel (one value per column).
Eigen::VectorXd rms(const Eigen::Ref<const Eigen::MatrixXd>& samples_by_channel);
Eigen::VectorXd rms(const TimeHistory& th);

// RMS error ratio m_i = RMS(a_i - a~_i) / RMS(a_i), eq. (8): the iteration's convergence
// figure. `desired` is a, `achieved` is a~; shapes must match. A desired channel with zero RMS
// gives +inf where the achieved one differs from it, 0 where it is zero too.
Eigen::VectorXd rms_error_ratio(const Eigen::Ref<const Eigen::MatrixXd>& desired,
                                const Eigen::Ref<const Eigen::MatrixXd>& achieved);
Eigen::VectorXd rms_error_ratio(const TimeHistory& desired, const TimeHistory& achieved);

// Mean squared error of each channel, mean over samples of (a - b)^2.
Eigen::VectorXd mean_squared_error(const Eigen::Ref<const Eigen::MatrixXd>& a,
                                   const Eigen::Ref<const Eigen::MatrixXd>& b);

}  // namespace rigdrive::signal
