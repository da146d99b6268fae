#include "rigdrive/control/composite_file.hpp"

#include "../sysid/mat5_fields.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/sysid/mat5.hpp"
#include "rigdrive/sysid/mat5_lookup.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace rigdrive::control {

namespace {

using sysid::mat5::Variable;
using Lookup = sysid::mat5::VariableLookup;
using sysid::mat5::column;

// Eigen's default storage is column-major, as MATLAB's: the data go over as they are.
Variable matrix(const std::string& name, const Eigen::MatrixXd& m) {
  return Variable::array(name, {static_cast<std::int32_t>(m.rows()), static_cast<std::int32_t>(m.cols())},
                         std::vector<double>(m.data(), m.data() + m.size()));
}

bool all_finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

double loss_norm_number(svr::LossNorm p) {
  switch (p) {
    case svr::LossNorm::one: return 1.0;
    case svr::LossNorm::two: return 2.0;
    case svr::LossNorm::infinity: return std::numeric_limits<double>::infinity();
  }
  return 2.0;
}

void check_psi(const sysid::InverseFir& linear, const NonlinearPart& psi) {
  validate(psi.window);
  const Eigen::Index inputs = psi.window.inputs(linear.responses());
  const svr::Model& m = psi.model;
  const auto bad = [](const std::string& what) { throw std::invalid_argument("composite model: psi " + what); };
  if (m.standardization.mean.size() != inputs || m.standardization.scale.size() != inputs) {
    bad("has " + std::to_string(m.standardization.mean.size()) + " inputs, its window (" + psi.window.describe() + ") on " +
        std::to_string(linear.responses()) + " response channels gives " + std::to_string(inputs));
  }
  if (m.n_support_vectors() > 0 && m.support_vectors.cols() != inputs) bad("support vectors do not have the window's inputs");
  if (m.coefficients.rows() != m.n_support_vectors()) bad("has a coefficient row count unlike its support vector count");
  if (m.bias.size() != linear.drives() || psi.target_scale.size() != linear.drives() ||
      (m.n_support_vectors() > 0 && m.coefficients.cols() != linear.drives())) {
    bad("has " + std::to_string(m.bias.size()) + " outputs, the linear part " + std::to_string(linear.drives()) +
        " drive channels");
  }
  if (!all_finite(m.support_vectors) || !all_finite(m.coefficients) || !m.bias.allFinite() ||
      !m.standardization.mean.allFinite() || !m.standardization.scale.allFinite() || !psi.target_scale.allFinite()) {
    bad("holds a non-finite number");
  }
}

std::vector<Variable> psi_variables(const NonlinearPart& psi, const PsiFit& fit, Eigen::Index inputs) {
  const svr::Model& m = psi.model;
  std::vector<Variable> v;
  v.push_back(Variable::text("psi_format", kPsiFormat));
  v.push_back(Variable::scalar("psi_format_version", kPsiFormatVersion));
  v.push_back(Variable::text("psi_description",
                             "psi(k) = (psi_coefficients' * K(psi_support_vectors, (x - psi_input_mean) ./ psi_input_scale) + "
                             "psi_bias) .* psi_target_scale, x(j*T+t) = a(k + psi_lags(t), j); drive = Hinv * a + psi"));
  v.push_back(Variable::array("psi_window", {1, 3},
                              {static_cast<double>(psi.window.first_lag), static_cast<double>(psi.window.last_lag),
                               static_cast<double>(psi.window.stride)}));
  const std::vector<int> lags = psi.window.lags();
  v.push_back(Variable::array("psi_lags", {1, static_cast<std::int32_t>(lags.size())}, std::vector<double>(lags.begin(), lags.end())));
  v.push_back(Variable::text("psi_kernel", std::string(svr::to_string(m.kernel.type))));
  v.push_back(Variable::scalar("psi_kernel_gamma", m.kernel.gamma));
  v.push_back(Variable::scalar("psi_kernel_coef0", m.kernel.coef0));
  v.push_back(Variable::scalar("psi_kernel_degree", m.kernel.degree));
  v.push_back(Variable::scalar("psi_loss_norm", loss_norm_number(m.loss_norm)));
  v.push_back(Variable::scalar("psi_C", m.C));
  v.push_back(Variable::scalar("psi_epsilon", m.epsilon));
  v.push_back(column("psi_input_mean", m.standardization.mean));
  v.push_back(column("psi_input_scale", m.standardization.scale));
  Eigen::MatrixXd sv = m.support_vectors;
  if (sv.rows() == 0) sv.resize(0, inputs);  // keep S x I even with no support vector
  Eigen::MatrixXd coef = m.coefficients;
  if (coef.rows() == 0) coef.resize(0, m.bias.size());
  v.push_back(matrix("psi_support_vectors", sv));
  v.push_back(matrix("psi_coefficients", coef));
  v.push_back(column("psi_bias", m.bias));
  v.push_back(column("psi_target_scale", psi.target_scale));
  v.push_back(Variable::text("psi_fit_record", fit.record));
  v.push_back(Variable::scalar("psi_fit_train_samples", static_cast<double>(fit.train_samples)));
  v.push_back(Variable::scalar("psi_fit_holdout_samples", static_cast<double>(fit.holdout_samples)));
  v.push_back(Variable::scalar("psi_fit_points", static_cast<double>(fit.points)));
  v.push_back(Variable::scalar("psi_fit_dual_objective", fit.dual_objective));
  v.push_back(Variable::scalar("psi_fit_gap", fit.gap));
  v.push_back(Variable::scalar("psi_fit_seconds", fit.seconds));
  v.push_back(Variable::scalar("psi_fit_iterations", static_cast<double>(fit.iterations)));
  v.push_back(Variable::scalar("psi_fit_converged", fit.converged ? 1.0 : 0.0));
  v.push_back(column("psi_fit_linear_train_rms", fit.linear_train_rms));
  v.push_back(column("psi_fit_composite_train_rms", fit.composite_train_rms));
  v.push_back(column("psi_fit_linear_holdout_rms", fit.linear_holdout_rms));
  v.push_back(column("psi_fit_composite_holdout_rms", fit.composite_holdout_rms));
  return v;
}


NonlinearPart read_psi(const Lookup& l, Eigen::Index drives, Eigen::Index responses) {
  NonlinearPart psi;
  const Eigen::VectorXd w = l.finite_vector("psi_window", 3);
  for (int i = 0; i < 3; ++i) {
    if (w[i] != std::floor(w[i]) || std::abs(w[i]) > 1e6) l.fail("psi_window", "holds a lag or stride that is not an integer");
  }
  psi.window = {static_cast<int>(w[0]), static_cast<int>(w[1]), static_cast<int>(w[2])};
  try {
    validate(psi.window);
  } catch (const std::invalid_argument& e) {
    l.fail("psi_window", std::string("is not a window: ") + e.what());
  }
  const std::vector<int> lags = psi.window.lags();
  const Eigen::VectorXd stored_lags = l.finite_vector("psi_lags", static_cast<Eigen::Index>(lags.size()));
  for (std::size_t t = 0; t < lags.size(); ++t) {
    if (stored_lags[static_cast<Eigen::Index>(t)] != lags[t]) l.fail("psi_lags", "does not match psi_window " + psi.window.describe());
  }
  const Eigen::Index inputs = psi.window.inputs(responses);

  svr::Model& m = psi.model;
  try {
    m.kernel.type = svr::parse_kernel_type(l.text("psi_kernel"));
  } catch (const std::invalid_argument& e) {
    l.fail("psi_kernel", std::string("is not a kernel: ") + e.what());
  }
  m.kernel.gamma = l.finite("psi_kernel_gamma");
  m.kernel.coef0 = l.finite("psi_kernel_coef0");
  const long long degree = l.integer("psi_kernel_degree");
  if (degree < 1 || degree > 1000) l.fail("psi_kernel_degree", "must be 1..1000");
  m.kernel.degree = static_cast<int>(degree);
  if (m.kernel.type != svr::KernelType::linear && !(m.kernel.gamma > 0.0)) l.fail("psi_kernel_gamma", "must be > 0 (resolved)");
  try {
    m.loss_norm = svr::loss_norm_from_number(l.scalar("psi_loss_norm"));
  } catch (const std::invalid_argument& e) {
    l.fail("psi_loss_norm", std::string("is not a loss norm: ") + e.what());
  }
  m.C = l.finite("psi_C");
  m.epsilon = l.finite("psi_epsilon");
  if (!(m.C > 0.0)) l.fail("psi_C", "must be > 0");
  if (!(m.epsilon >= 0.0)) l.fail("psi_epsilon", "must be >= 0");
  m.standardization.mean = l.finite_vector("psi_input_mean", inputs);
  m.standardization.scale = l.finite_vector("psi_input_scale", inputs);
  if (!(m.standardization.scale.array() > 0.0).all()) l.fail("psi_input_scale", "holds a value <= 0");
  m.support_vectors = l.matrix("psi_support_vectors", -1, inputs);
  m.coefficients = l.matrix("psi_coefficients", m.support_vectors.rows(), drives);
  m.bias = l.finite_vector("psi_bias", drives);
  psi.target_scale = l.finite_vector("psi_target_scale", drives);
  if (!(psi.target_scale.array() > 0.0).all()) l.fail("psi_target_scale", "holds a value <= 0");
  return psi;
}

PsiFit read_psi_fit(const Lookup& l, Eigen::Index drives) {
  PsiFit f;
  const auto count = [&](const char* var) {
    const long long x = l.integer(var);
    if (x < 0) l.fail(var, "is negative");
    return static_cast<Eigen::Index>(x);
  };
  if (l.has("psi_fit_record")) f.record = l.text("psi_fit_record");
  if (l.has("psi_fit_train_samples")) f.train_samples = count("psi_fit_train_samples");
  if (l.has("psi_fit_holdout_samples")) f.holdout_samples = count("psi_fit_holdout_samples");
  if (l.has("psi_fit_points")) f.points = count("psi_fit_points");
  if (l.has("psi_fit_dual_objective")) f.dual_objective = l.finite("psi_fit_dual_objective");
  if (l.has("psi_fit_gap")) f.gap = l.finite("psi_fit_gap");
  if (l.has("psi_fit_seconds")) f.seconds = l.finite("psi_fit_seconds");
  if (l.has("psi_fit_iterations")) f.iterations = static_cast<std::int64_t>(count("psi_fit_iterations"));
  if (l.has("psi_fit_converged")) f.converged = l.finite("psi_fit_converged") != 0.0;
  f.linear_train_rms = l.optional_vector("psi_fit_linear_train_rms", drives);
  f.composite_train_rms = l.optional_vector("psi_fit_composite_train_rms", drives);
  f.linear_holdout_rms = l.optional_vector("psi_fit_linear_holdout_rms", drives);
  f.composite_holdout_rms = l.optional_vector("psi_fit_composite_holdout_rms", drives);
  return f;
}

}  // namespace

CompositeInverse CompositeModelFile::inverse() const {
  CompositeInverse c(linear.model);
  if (psi) c.set_nonlinear(*psi);
  return c;
}

sysid::FitReport linear_fit_of(const sysid::ModelFile& linear) {
  sysid::FitReport f;
  f.regularizer = linear.regularizer;
  f.gamma = linear.gamma;
  f.gamma_from_gcv = linear.gamma_from_gcv;
  f.train_samples = linear.train_samples;
  f.holdout_samples = linear.holdout_samples;
  f.train_mse = linear.train_mse;
  f.holdout_mse = linear.holdout_mse;
  return f;
}

std::vector<std::uint8_t> encode_composite_file(const sysid::InverseFir& linear, const sysid::FitReport* linear_fit,
                                                const NonlinearPart* psi, const PsiFit* fit) {
  std::vector<std::uint8_t> bytes = sysid::encode_model_file(linear, linear_fit);
  if (!psi) return bytes;
  check_psi(linear, *psi);
  // The inverse model's variables as sysid writes them, then psi's: one encoder owns the linear
  // part's layout, and a linear-only reader finds everything it expects.
  std::vector<Variable> vars = sysid::mat5::decode(bytes, "<composite model>");
  const PsiFit none;
  for (auto& v : psi_variables(*psi, fit ? *fit : none, psi->window.inputs(linear.responses()))) vars.push_back(std::move(v));
  return sysid::mat5::encode(vars, "rigdrive composite model: rigdrive.inverse_fir v1 + rigdrive.composite_psi v1");
}

void write_composite_file(const std::string& path, const sysid::InverseFir& linear, const sysid::FitReport* linear_fit,
                          const NonlinearPart* psi, const PsiFit* fit) {
  io::write_file_atomically(path, encode_composite_file(linear, linear_fit, psi, fit));
}

void write_composite_file(const std::string& path, const CompositeModelFile& file) {
  const sysid::FitReport lf = linear_fit_of(file.linear);
  write_composite_file(path, file.linear.model, &lf, file.psi ? &*file.psi : nullptr, &file.psi_fit);
}

CompositeModelFile read_composite_file(const std::string& path) {
  const std::string bytes = io::read_file_bytes(path);
  return decode_composite_file(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), path);
}

CompositeModelFile decode_composite_file(std::span<const std::uint8_t> bytes, const std::string& name) {
  CompositeModelFile out;
  out.linear = sysid::decode_model_file(bytes, name);  // the linear part, checked by its own reader
  const Lookup l(sysid::mat5::decode(bytes, name), name);
  if (!l.has("psi_format")) return out;  // a plain inverse model: psi not trained
  if (l.text("psi_format") != kPsiFormat) l.fail("psi_format", "is not '" + std::string(kPsiFormat) + "'");
  out.psi_format_version = l.format_version("psi_format_version", kPsiFormatVersion);
  const Eigen::Index n = out.linear.model.drives(), m = out.linear.model.responses();
  out.psi = read_psi(l, n, m);
  out.psi_fit = read_psi_fit(l, n);
  return out;
}

}  // namespace rigdrive::control
