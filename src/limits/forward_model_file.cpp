#include "rigdrive/limits/forward_model_file.hpp"

#include "../sysid/mat5_fields.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/sysid/mat5.hpp"
#include "rigdrive/sysid/mat5_lookup.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include <cmath>
#include <stdexcept>

namespace rigdrive::limits {

using sysid::mat5::Variable;
using sysid::mat5::column;

std::vector<std::uint8_t> encode_forward_model_file(const ForwardModel& model, const sysid::FitReport* fit) {
  const Eigen::Index n = model.drives(), m = model.responses();
  const int r = model.taps();
  if (r == 0) throw std::invalid_argument("limits: cannot write an empty forward model");
  std::vector<double> h(static_cast<std::size_t>(m * n * r));
  for (int i = 0; i < r; ++i) {
    for (Eigen::Index c = 0; c < n; ++c) {
      for (Eigen::Index j = 0; j < m; ++j) h[static_cast<std::size_t>(j + m * (c + n * i))] = model.tap(i)(j, c);
    }
  }
  std::vector<double> lags;
  for (int i = 0; i < r; ++i) lags.push_back(i);
  std::vector<Variable> v;
  v.push_back(Variable::text("rigdrive_format", kForwardModelFormat));
  v.push_back(Variable::scalar("format_version", kForwardModelFormatVersion));
  v.push_back(Variable::text("description",
                             "Causal forward FIR: y(k) = sum_i H(:,:,i+1) * c(k - i), i = 0..max_lag, c = 0 before the "
                             "record; responses x drives per lag"));
  v.push_back(Variable::array("H", {static_cast<std::int32_t>(m), static_cast<std::int32_t>(n), r}, std::move(h)));
  v.push_back(Variable::array("lags", {1, r}, std::move(lags)));
  v.push_back(Variable::scalar("max_lag", model.max_lag()));
  v.push_back(Variable::scalar("sample_rate_hz", model.sample_rate()));
  sysid::mat5::append_channels(v, "drive", model.drive_channels(), n, "DRIVE");
  sysid::mat5::append_channels(v, "response", model.response_channels(), m, "RESPONSE");
  const sysid::FitReport empty;
  const sysid::FitReport& f = fit ? *fit : empty;
  v.push_back(Variable::text("regularizer", f.regularizer));
  v.push_back(Variable::scalar("gamma", f.gamma));
  v.push_back(Variable::scalar("gamma_from_gcv", f.gamma_from_gcv ? 1.0 : 0.0));
  v.push_back(Variable::scalar("train_samples", static_cast<double>(f.train_samples)));
  v.push_back(Variable::scalar("holdout_samples", static_cast<double>(f.holdout_samples)));
  v.push_back(column("train_error_ratio", f.train_error_ratio));
  v.push_back(column("holdout_error_ratio", f.holdout_error_ratio));
  v.push_back(Variable::text("created_by", std::string("rigdrive ") + RIGDRIVE_VERSION));
  return sysid::mat5::encode(v, "rigdrive forward FIR model, format rigdrive.forward_fir version 1");
}

void write_forward_model_file(const std::string& path, const ForwardModel& model, const sysid::FitReport* fit) {
  io::write_file_atomically(path, encode_forward_model_file(model, fit));
}

ForwardModelFile read_forward_model_file(const std::string& path) {
  const std::string bytes = io::read_file_bytes(path);
  return decode_forward_model_file(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), path);
}

ForwardModelFile decode_forward_model_file(std::span<const std::uint8_t> bytes, const std::string& name) {
  const sysid::mat5::VariableLookup l(sysid::mat5::decode(bytes, name), name, "forward model variable");
  const Variable* marker = l.find("rigdrive_format");
  if (marker == nullptr || marker->kind != Variable::Kind::Char) {
    throw std::runtime_error(name + ": not a rigdrive model file (it has no rigdrive_format text); a forward model is "
                             "made by 'rigdrive drive identify'");
  }
  const std::string format = marker->as_text();
  if (format == sysid::kModelFormat) {
    throw std::runtime_error(name + ": this is an inverse model (" + format +
                             ": the drive for a response, as 'rigdrive sysid' writes it), not a forward model (" +
                             kForwardModelFormat + "); identify the forward model with 'rigdrive drive identify'");
  }
  if (format != kForwardModelFormat) {
    throw std::runtime_error(name + ": a '" + format + "' file, not a forward model (" + kForwardModelFormat + ")");
  }
  ForwardModelFile out;
  out.format_version = l.format_version("format_version", kForwardModelFormatVersion);
  const Variable& h = l.get("H", Variable::Kind::Double);
  const auto [m, n, lags] = l.dims3("H", "responses x drives x lags");
  const int r = static_cast<int>(lags);
  if (l.integer("max_lag") != r - 1) l.fail("max_lag", "does not match the " + std::to_string(r) + " lags of H");
  std::vector<Eigen::MatrixXd> taps(static_cast<std::size_t>(r), Eigen::MatrixXd(m, n));
  for (int i = 0; i < r; ++i) {
    for (Eigen::Index c = 0; c < n; ++c) {
      for (Eigen::Index j = 0; j < m; ++j) {
        const double x = h.real[static_cast<std::size_t>(j + m * (c + n * i))];
        if (!std::isfinite(x)) {
          l.fail("H", "holds a non-finite tap (NaN or Inf) at response " + std::to_string(j + 1) + ", drive " +
                          std::to_string(c + 1) + ", lag " + std::to_string(i));
        }
        taps[static_cast<std::size_t>(i)](j, c) = x;
      }
    }
  }
  const double fs = l.finite("sample_rate_hz");
  if (!(fs > 0.0)) l.fail("sample_rate_hz", "must be positive");
  out.model = ForwardModel(std::move(taps), fs);
  const auto dn = l.rows("drive_names", n), du = l.rows("drive_units", n);
  const auto rn = l.rows("response_names", m), ru = l.rows("response_units", m);
  std::vector<signal::ChannelInfo> drives, responses;
  for (Eigen::Index c = 0; c < n; ++c) drives.push_back({dn[static_cast<std::size_t>(c)], du[static_cast<std::size_t>(c)]});
  for (Eigen::Index j = 0; j < m; ++j) responses.push_back({rn[static_cast<std::size_t>(j)], ru[static_cast<std::size_t>(j)]});
  out.model.set_channels(std::move(drives), std::move(responses));
  out.fit.regularizer = l.get("regularizer", Variable::Kind::Char).as_text();
  out.fit.gamma = l.finite("gamma");
  out.fit.gamma_from_gcv = l.finite("gamma_from_gcv") != 0.0;
  out.fit.train_samples = static_cast<Eigen::Index>(l.integer("train_samples"));
  out.fit.holdout_samples = static_cast<Eigen::Index>(l.integer("holdout_samples"));
  out.fit.train_error_ratio = l.optional_vector("train_error_ratio", m);
  out.fit.holdout_error_ratio = l.optional_vector("holdout_error_ratio", m);
  if (const Variable* c = l.find("created_by"); c != nullptr && c->kind == Variable::Kind::Char) out.created_by = c->as_text();
  return out;
}

}  // namespace rigdrive::limits
