#pragma once
// Gauss-Newton through a forward composite model (issue 16): the drive change is found through a
// model of the rig in the drive -> response direction, linearized along the current drive,
//
//     F(u) = H * u + g(phi_u),
//
// H the causal forward FIR (drive to response), g a vector-valued SVR on what H leaves,
// r = y - H * u, trained on every play so far (observe-adapt's data, roles swapped: its regressor
// phi_u(k) stacks drive samples u(k + lag), lags <= 0). Each proposal is one Levenberg-Marquardt
// step on the MEASURED error e = a - y of the best play,
//
//     du = argmin ||W (e - J du)||^2 + mu ||du||^2,   J = H + dg/du (along u_best),
//
// solved matrix-free by conjugate gradients on the normal equations, J and J^T applied as the
// FIR's convolution and correlation plus the SVR's per-sample kernel gradients. Optionally J also
// takes the plays' own secants (multi-secant, least-change): J (u_j - u_best) = y_j - y_best for
// the latest plays, so that the rig's measured answers to earlier steps correct the model where it
// was wrong, with no regressor to choose. The inverse models' corrections (Hinv * e, psi's
// gradient at the desired response) describe the rig where the drive is headed; this Jacobian
// describes it where the drive is, which is where it stops being linear (a tire off its pad).
//
// H is a sysid::InverseFir whose lags start at 0 and whose "response" side reads the drive (the
// FIR of limits::identify_forward_fir, which this part may not include).

#include "rigdrive/control/composite.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/control/strategies.hpp"

#include <optional>
#include <string>
#include <vector>

namespace rigdrive::control {

struct GaussNewtonOptions {
  // mu = lambda s, s = sum_i ||W H(i)||_F^2 / n, H's mean energy gain per actuator: unit-free.
  double lambda = 1e-3;
  // The damping's operator D in mu ||D du||^2: 0 the identity (plain Levenberg-Marquardt), 1 the
  // first difference along time, which damps a step in proportion to its frequency squared (the
  // forward drive solve's default, limits/drive_solve.hpp): the high band, where the noise run
  // excited H least.
  int damping_order = 0;
  int cg_iterations = 60;
  double cg_tolerance = 1e-4;  // on the normal equations' residual, relative to the right-hand side
  bool residual_model = true;  // train g on the plays; false: J = H (and the secants)
  int secants = 0;             // the latest plays whose secants correct J (0: none)
  double secant_segment_s = 0.0;  // their least change per time segment of this length (0: the whole record)
};

// J at one drive, matrix-free: J du and J^T w. Exposed for tests.
class ForwardJacobian {
 public:
  // H's taps must be responses x drives at lags 0..K. `drive` is u (samples x n) the Jacobian is
  // taken at; `residual` the trained g or nothing. Keeps a reference to `forward`.
  ForwardJacobian(const sysid::InverseFir& forward, const Eigen::MatrixXd& drive, const NonlinearPart* residual);
  // Least-change secants: after this, J du_j = dy_j for each pair. With `segment_samples` > 0 the
  // change is least within each time segment of that length on its own (block diagonal in time):
  // the plays' answers then correct the model where in the record they differ from it, not one
  // rank-p change spread over the whole record. 0: one segment.
  void add_secants(const std::vector<Eigen::MatrixXd>& du, const std::vector<Eigen::MatrixXd>& dy,
                   Eigen::Index segment_samples = 0);
  Eigen::MatrixXd apply(const Eigen::MatrixXd& du) const;            // samples x m
  Eigen::MatrixXd apply_transpose(const Eigen::MatrixXd& w) const;   // samples x n

 private:
  Eigen::MatrixXd base(const Eigen::MatrixXd& du) const;
  Eigen::MatrixXd base_transpose(const Eigen::MatrixXd& w) const;
  const sysid::InverseFir& forward_;
  std::vector<int> lags_;
  std::vector<Eigen::MatrixXd> gradient_;  // per sample: m x (n lags), in response units per drive unit
  void add_secant_term(const std::vector<Eigen::MatrixXd>& from, const std::vector<Eigen::MatrixXd>& to,
                       const Eigen::MatrixXd& x, Eigen::MatrixXd& out) const;
  // Secant correction, per segment s: J += R_s (U_s^T U_s)^-1 U_s^T, U the drive differences, R
  // what J left of the response differences, both cut to the segment.
  std::vector<Eigen::MatrixXd> secant_u_, secant_r_, secant_gram_inverse_;
  Eigen::Index segment_ = 0;
  Eigen::Index samples_ = 0, n_ = 0, m_ = 0;
};

class GaussNewtonForward : public Strategy {
 public:
  // `forward`: H as above. `first`: the first drive for a desired response (e.g. Hinv *). `training`:
  // g's training set with swapped roles, possibly holding the noise run already (its window's
  // lags must all be <= 0: g is causal as the rig is).
  GaussNewtonForward(sysid::InverseFir forward, InverseFn first, TrainingSet training, GaussNewtonOptions options = {},
                     Log log = {}, std::string label = "gauss-newton");
  std::string name() const override { return label_; }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override;
  void observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) override;
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override;

 private:
  sysid::InverseFir forward_;
  InverseFn first_;
  TrainingSet training_;
  std::optional<NonlinearPart> residual_;
  GaussNewtonOptions options_;
  Log log_;
  std::string label_;
  Eigen::VectorXd weights_;  // W: 1 / RMS of the desired response, fixed at the first drive
  std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXd>> plays_;  // (u, y), latest last
};

// Adds one record to a training set of g: the residual y - H * u at phi_u (TrainingSet with the
// roles swapped).
void add_forward_record(TrainingSet& training, const sysid::InverseFir& forward, const signal::TimeHistory& drive,
                        const signal::TimeHistory& response, bool identification_record);

}  // namespace rigdrive::control
