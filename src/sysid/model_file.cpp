#include "rigdrive/sysid/model_file.hpp"

#include "mat5_fields.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/sysid/mat5.hpp"
#include "rigdrive/sysid/mat5_lookup.hpp"

#include <cmath>
#include <stdexcept>

namespace rigdrive::sysid {

using mat5::Variable;
using mat5::column;

std::vector<std::uint8_t> encode_model_file(const InverseFir& model, const FitReport* fit) {
  const Eigen::Index n = model.drives(), m = model.responses();
  const int r = model.taps();
  std::vector<double> h(static_cast<std::size_t>(n * m * r));
  for (int p = 0; p < r; ++p) {
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index c = 0; c < n; ++c) {
        h[static_cast<std::size_t>(c + n * (j + m * p))] = model.tap(model.kmin() + p)(c, j);
      }
    }
  }
  std::vector<double> lags;
  for (int k = model.kmin(); k <= model.kmax(); ++k) lags.push_back(k);
  std::vector<Variable> v;
  v.push_back(Variable::text("rigdrive_format", kModelFormat));
  v.push_back(Variable::scalar("format_version", kModelFormatVersion));
  v.push_back(Variable::text("description",
                             "Acausal inverse FIR: c(k) = sum_p Hinv(:,:,p) * a(k - lags(p)), a = 0 outside the "
                             "record; drives x responses per lag"));
  v.push_back(Variable::array("Hinv", {static_cast<std::int32_t>(n), static_cast<std::int32_t>(m), r}, std::move(h)));
  v.push_back(Variable::array("lags", {1, r}, std::move(lags)));
  v.push_back(Variable::scalar("kmin", model.kmin()));
  v.push_back(Variable::scalar("kmax", model.kmax()));
  v.push_back(Variable::scalar("sample_rate_hz", model.sample_rate()));
  // Unnamed channels are CH1.., as InverseFir::apply names its drive channels.
  mat5::append_channels(v, "drive", model.drive_channels(), n, "CH");
  mat5::append_channels(v, "response", model.response_channels(), m, "CH");
  v.push_back(column("drive_scale", model.drive_scale()));
  v.push_back(column("response_scale", model.response_scale()));
  const FitReport empty;
  const FitReport& f = fit ? *fit : empty;
  v.push_back(Variable::text("regularizer", f.regularizer));
  v.push_back(Variable::scalar("gamma", f.gamma));
  v.push_back(Variable::scalar("gamma_from_gcv", f.gamma_from_gcv ? 1.0 : 0.0));
  v.push_back(Variable::scalar("train_samples", static_cast<double>(f.train_samples)));
  v.push_back(Variable::scalar("holdout_samples", static_cast<double>(f.holdout_samples)));
  v.push_back(column("train_mse", f.train_mse));
  v.push_back(column("holdout_mse", f.holdout_mse));
  v.push_back(Variable::text("created_by", std::string("rigdrive ") + RIGDRIVE_VERSION));
  return mat5::encode(v, "rigdrive inverse FIR model, format rigdrive.inverse_fir version 1");
}

void write_model_file(const std::string& path, const InverseFir& model, const FitReport* fit) {
  io::write_file_atomically(path, encode_model_file(model, fit));
}

ModelFile read_model_file(const std::string& path) {
  const std::string bytes = io::read_file_bytes(path);
  return decode_model_file(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), path);
}

ModelFile decode_model_file(std::span<const std::uint8_t> bytes, const std::string& name) {
  const mat5::VariableLookup l(mat5::decode(bytes, name), name);
  if (l.get("rigdrive_format", Variable::Kind::Char).as_text() != kModelFormat) {
    l.fail("rigdrive_format", "is not '" + std::string(kModelFormat) + "'");
  }
  ModelFile out;
  out.format_version = l.format_version("format_version", kModelFormatVersion);
  const Variable& h = l.get("Hinv", Variable::Kind::Double);
  const auto [n, m, lags] = l.dims3("Hinv", "drives x responses x lags");
  const int r = static_cast<int>(lags);
  const long long kmin = l.integer("kmin"), kmax = l.integer("kmax");
  if (kmax - kmin + 1 != r) l.fail("kmax", "does not match the " + std::to_string(r) + " lags of Hinv");
  std::vector<Eigen::MatrixXd> taps(static_cast<std::size_t>(r), Eigen::MatrixXd(n, m));
  for (int p = 0; p < r; ++p) {
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index c = 0; c < n; ++c) {
        const double x = h.real[static_cast<std::size_t>(c + n * (j + m * p))];
        if (!std::isfinite(x)) l.fail("Hinv", "holds a non-finite tap");
        taps[static_cast<std::size_t>(p)](c, j) = x;
      }
    }
  }
  out.model = InverseFir(static_cast<int>(kmin), std::move(taps), l.finite("sample_rate_hz"));
  const auto dn = l.rows("drive_names", n), du = l.rows("drive_units", n);
  const auto rn = l.rows("response_names", m), ru = l.rows("response_units", m);
  for (Eigen::Index c = 0; c < n; ++c) out.model.drive_channels().push_back({dn[static_cast<std::size_t>(c)], du[static_cast<std::size_t>(c)]});
  for (Eigen::Index j = 0; j < m; ++j) out.model.response_channels().push_back({rn[static_cast<std::size_t>(j)], ru[static_cast<std::size_t>(j)]});
  out.model.drive_scale() = l.vector("drive_scale", n);
  out.model.response_scale() = l.vector("response_scale", m);
  out.regularizer = l.get("regularizer", Variable::Kind::Char).as_text();
  out.gamma = l.finite("gamma");
  out.gamma_from_gcv = l.finite("gamma_from_gcv") != 0.0;
  out.train_samples = static_cast<Eigen::Index>(l.integer("train_samples"));
  out.holdout_samples = static_cast<Eigen::Index>(l.integer("holdout_samples"));
  out.train_mse = l.vector("train_mse", -1);
  out.holdout_mse = l.vector("holdout_mse", -1);
  if (l.has("created_by")) out.created_by = l.get("created_by", Variable::Kind::Char).as_text();
  return out;
}

}  // namespace rigdrive::sysid
