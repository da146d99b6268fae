#include "rigdrive/sysid/identify.hpp"

#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/signal/sample_rate.hpp"
#include "rigdrive/sysid/cholesky.hpp"
#include "rigdrive/sysid/gcv.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace rigdrive::sysid {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("sysid: " + what); }

std::string channel_label(const signal::TimeHistory& th, Eigen::Index c) {
  const std::string& name = th.info(c).name;
  return name.empty() ? "channel " + std::to_string(c + 1) : "channel '" + name + "'";
}

void check_finite(const signal::TimeHistory& th, const char* what) {
  for (Eigen::Index c = 0; c < th.channels(); ++c) {
    for (Eigen::Index k = 0; k < th.samples(); ++k) {
      if (!std::isfinite(th(k, c))) {
        bad(std::string(what) + " " + channel_label(th, c) + " has " + (std::isnan(th(k, c)) ? "NaN" : "Inf") +
            " at sample " + std::to_string(k) + " (t = " + std::to_string(static_cast<double>(k) * th.delta_t()) +
            " s)");
      }
    }
  }
}

void validate(const signal::TimeHistory& drive, const signal::TimeHistory& response, const IdentifyOptions& o) {
  if (drive.channels() == 0) bad("the drive has no channels");
  if (response.channels() == 0) bad("the response has no channels");
  if (drive.samples() != response.samples()) {
    bad("drive and response lengths differ: " + std::to_string(drive.samples()) + " vs " +
        std::to_string(response.samples()) + " samples");
  }
  if (!signal::same_rate(drive, response)) {
    bad("drive and response sample rates differ: the drive runs at " +
        signal::describe_rates(drive, response.sample_rate(), "the response's"));
  }
  if (o.kmin > o.kmax) bad("kmin (" + std::to_string(o.kmin) + ") is above kmax (" + std::to_string(o.kmax) + ")");
  if (!(o.holdout_fraction >= 0.0 && o.holdout_fraction < 0.9)) {
    bad("the held-out fraction must lie in [0, 0.9), got " + std::to_string(o.holdout_fraction));
  }
  if (!o.auto_gamma && !(o.gamma >= 0.0 && std::isfinite(o.gamma))) {
    bad("gamma must be finite and >= 0, got " + std::to_string(o.gamma));
  }
  if (o.regularizer.kind == RegularizerKind::None && (o.auto_gamma || o.gamma > 0.0)) {
    bad("gamma was given but the regularizer is 'none': choose ridge, decay, band or combined");
  }
  check_finite(drive, "drive");
  check_finite(response, "response");
}

Eigen::VectorXd channel_rms(const Eigen::Ref<const Eigen::MatrixXd>& x, const signal::TimeHistory& th,
                            const char* what) {
  Eigen::VectorXd s = signal::rms(x);
  for (Eigen::Index c = 0; c < s.size(); ++c) {
    if (!(s[c] > 0.0)) bad(std::string(what) + " " + channel_label(th, c) + " is zero over the training part");
  }
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Eigen::MatrixXd block_penalty(const Eigen::MatrixXd& q0, Eigen::Index m) {
  const Eigen::Index r = q0.rows();
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(m * r, m * r);
  for (Eigen::Index j = 0; j < m; ++j) q.block(j * r, j * r, r, r) = q0;
  return q;
}

Eigen::MatrixXd solve_regularized(const NormalEquations& ne, const Eigen::MatrixXd& q0, double gamma, double* rcond) {
  const Eigen::Index r = ne.kmax - ne.kmin + 1;
  const Eigen::Index mr = ne.gram.rows();
  if (q0.rows() != r || q0.cols() != r) bad("lag penalty is not r x r");
  Eigen::MatrixXd a = ne.gram;
  if (gamma > 0.0) {
    for (Eigen::Index j = 0; j * r < mr; ++j) a.block(j * r, j * r, r, r) += gamma * q0;
  }
  CholeskyResult chol = cholesky_solve(a, ne.cross);
  const double rc = chol.rcond;
  if (rcond) *rcond = rc;
  // Below ~100 eps the solution's digits are noise: the data do not determine every tap.
  if (!chol.positive_definite || !(rc > 100.0 * std::numeric_limits<double>::epsilon())) {
    std::ostringstream os;
    os << "the normal equations of " << mr << " unknowns per drive channel are singular (reciprocal condition "
       << rc << "): the response does not determine every tap. ";
    if (gamma > 0.0) {
      os << "Increase gamma (now " << gamma << ") or try --gamma auto.";
    } else {
      os << "Add a regularizer: --reg ridge, --reg decay (mu, k_s) or --reg band (f_low, f_up) with --gamma > 0 "
            "or --gamma auto; or shorten kmin..kmax.";
    }
    throw SingularSystemError("sysid: " + os.str());
  }
  return std::move(chol.x);
}

Identification identify_inverse_fir(const signal::TimeHistory& drive, const signal::TimeHistory& response,
                                    const IdentifyOptions& o) {
  validate(drive, response, o);
  const Eigen::Index l = drive.samples(), n = drive.channels(), m = response.channels();
  const Eigen::Index r = static_cast<Eigen::Index>(o.kmax) - o.kmin + 1;
  const Eigen::Index holdout = static_cast<Eigen::Index>(std::floor(o.holdout_fraction * static_cast<double>(l)));
  const Eigen::Index train = l - holdout;
  if (train < m * r) {
    bad("too few samples: " + std::to_string(train) + " training samples for " + std::to_string(m) +
        " response channels x " + std::to_string(r) + " taps = " + std::to_string(m * r) +
        " unknowns per drive channel; record longer or shorten kmin..kmax");
  }
  const Eigen::MatrixXd q0 = lag_penalty(o.regularizer, o.kmin, o.kmax, drive.sample_rate());

  const auto rows = Eigen::seqN(0, train);
  const Eigen::VectorXd drive_scale = channel_rms(drive.data()(rows, Eigen::all), drive, "drive");
  const Eigen::VectorXd response_scale = channel_rms(response.data()(rows, Eigen::all), response, "response");
  const Eigen::MatrixXd nn = drive.data()(rows, Eigen::all) * drive_scale.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd rn = response.data()(rows, Eigen::all) * response_scale.cwiseInverse().asDiagonal();

  FitReport fit;
  fit.train_samples = train;
  fit.holdout_samples = holdout;
  fit.regularizer = describe(o.regularizer);
  auto t0 = std::chrono::steady_clock::now();
  const NormalEquations ne = lagged_normal_equations(rn, nn, o.kmin, o.kmax);
  fit.seconds_normal_equations = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  double gamma = o.gamma;
  if (o.auto_gamma) {
    const GcvChoice choice = choose_gamma_gcv(ne, block_penalty(q0, m), train);
    gamma = choice.gamma;
    fit.gamma_from_gcv = true;
    fit.gcv_score = choice.score;
    fit.effective_parameters = choice.effective_parameters;
  }
  fit.gamma = gamma;
  const Eigen::MatrixXd x = solve_regularized(ne, q0, gamma, &fit.reciprocal_condition);
  fit.seconds_solve = seconds_since(t0);

  // Back to physical units: n_c = s_c ñ_c and r_j = s_j r̃_j give Hinv_cj = (s_c / s_j) H̃_cj.
  std::vector<Eigen::MatrixXd> taps(static_cast<std::size_t>(r), Eigen::MatrixXd(n, m));
  for (Eigen::Index p = 0; p < r; ++p) {
    for (Eigen::Index c = 0; c < n; ++c) {
      for (Eigen::Index j = 0; j < m; ++j) {
        taps[static_cast<std::size_t>(p)](c, j) = x(j * r + p, c) * drive_scale[c] / response_scale[j];
      }
    }
  }
  Identification out{InverseFir(o.kmin, std::move(taps), drive.sample_rate()), std::move(fit)};
  out.model.drive_channels() = drive.channel_infos();
  out.model.response_channels() = response.channel_infos();
  out.model.drive_scale() = drive_scale;
  out.model.response_scale() = response_scale;

  // Training fit as the objective sees it (the training part on its own, zero padded); the
  // held-out part predicted from the whole response, so its first samples see real history.
  const Eigen::MatrixXd train_pred = out.model.apply(response.data()(rows, Eigen::all));
  out.fit.train_mse = signal::mean_squared_error(drive.data()(rows, Eigen::all), train_pred);
  out.fit.train_error_ratio = signal::rms_error_ratio(drive.data()(rows, Eigen::all), train_pred);
  if (holdout > 0) {
    const auto held = Eigen::seqN(train, holdout);
    const Eigen::MatrixXd pred = out.model.apply(response.data());
    out.fit.holdout_mse = signal::mean_squared_error(drive.data()(held, Eigen::all), pred(held, Eigen::all));
    out.fit.holdout_error_ratio = signal::rms_error_ratio(drive.data()(held, Eigen::all), pred(held, Eigen::all));
  }
  return out;
}

}  // namespace rigdrive::sysid
