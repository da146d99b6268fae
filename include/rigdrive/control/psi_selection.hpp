#pragma once
// psi's C and epsilon chosen by held-out error instead of fixed (issue 16): with a tube narrower
// than the noise on what Hinv leaves, nearly every point becomes a support vector and psi fits
// the noise, not the nonlinearity. A small grid is trained on most of the points and scored on
// the rest: every fifth block of consecutive points (neighbouring samples are nearly the same
// point, so single held-out points would score a fit to noise as good; one block at the end of a
// noise ramp would score extrapolation to its largest amplitudes).

#include "rigdrive/svr/train.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rigdrive::control {

struct PsiSelectionOptions {
  bool enabled = false;                       // off: C and epsilon as given
  std::vector<double> C_grid{0.3, 1.0, 3.0};  // on targets scaled to unit RMS
  std::vector<double> epsilon_grid{0.05, 0.2, 0.8};
  double holdout_fraction = 0.2;              // share of the points held out, in blocks
  Eigen::Index blocks = 50;                   // blocks of consecutive points the set is cut into
};

struct PsiCandidate {
  double C = 0, epsilon = 0;
  double holdout_rms = 0;  // RMS over the held-out points and channels of target - psi
  Eigen::Index support_vectors = 0;
};

struct PsiSelection {
  double C = 0, epsilon = 0;  // the candidate with the least held-out error
  std::vector<PsiCandidate> candidates;
  double zero_rms = 0;        // the held-out RMS of psi = 0, for reference: the residual's own
  double seconds = 0;         // the whole grid's training
  std::string describe() const;
};

// inputs: points x regressors, targets: points x channels, in the order of the record. `base`
// gives the kernel, loss norm and SMO settings. Throws std::invalid_argument on an empty grid,
// a grid value <= 0, a held-out share outside (0, 0.5], fewer than 2 blocks or fewer than 20 points.
PsiSelection select_psi_parameters(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::MatrixXd>& targets,
                                   const svr::TrainOptions& base, const PsiSelectionOptions& options);

}  // namespace rigdrive::control
