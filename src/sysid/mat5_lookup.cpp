#include "rigdrive/sysid/mat5_lookup.hpp"

#include <cmath>
#include <stdexcept>

namespace rigdrive::sysid::mat5 {

VariableLookup::VariableLookup(std::vector<Variable> variables, std::string file, std::string what)
    : file_(std::move(file)), what_(std::move(what)) {
  for (auto& v : variables) vars_[v.name] = std::move(v);
}

void VariableLookup::fail(const std::string& var, const std::string& why) const {
  throw std::runtime_error(file_ + ": " + what_ + " '" + var + "' " + why);
}

const Variable* VariableLookup::find(const std::string& var) const {
  auto it = vars_.find(var);
  return it == vars_.end() ? nullptr : &it->second;
}

const Variable& VariableLookup::get(const std::string& var, Variable::Kind kind) const {
  const Variable* v = find(var);
  if (v == nullptr) fail(var, "is missing");
  if (v->kind != kind) fail(var, kind == Variable::Kind::Char ? "is not text" : "is not numeric");
  return *v;
}

std::string VariableLookup::text(const std::string& var) const {
  const Variable& v = get(var, Variable::Kind::Char);
  if (v.dims.size() != 2 || v.dims[0] > 1) fail(var, "is not one line of text");
  return v.as_text();
}

double VariableLookup::scalar(const std::string& var) const {
  const Variable& v = get(var, Variable::Kind::Double);
  if (v.real.size() != 1) fail(var, "is not a scalar");
  if (std::isnan(v.real[0])) fail(var, "is NaN");
  return v.real[0];
}

double VariableLookup::finite(const std::string& var) const {
  const double x = scalar(var);
  if (!std::isfinite(x)) fail(var, "is not finite");
  return x;
}

long long VariableLookup::integer(const std::string& var) const {
  const double x = finite(var);
  if (x != std::floor(x) || std::abs(x) > 1e15) fail(var, "is not an integer");
  return static_cast<long long>(x);
}

int VariableLookup::format_version(const std::string& var, int supported) const {
  const long long v = integer(var);
  if (v != supported) fail(var, "is " + std::to_string(v) + "; this rigdrive reads version " + std::to_string(supported));
  return static_cast<int>(v);
}

std::array<Eigen::Index, 3> VariableLookup::dims3(const std::string& var, const std::string& layout) const {
  std::vector<std::int32_t> d = get(var, Variable::Kind::Double).dims;
  while (d.size() < 3) d.push_back(1);
  if (d.size() != 3 || d[0] < 1 || d[1] < 1 || d[2] < 1) fail(var, "is not " + layout);
  return {d[0], d[1], d[2]};
}

Eigen::VectorXd VariableLookup::vector(const std::string& var, Eigen::Index expected) const {
  const Variable& v = get(var, Variable::Kind::Double);
  const auto size = static_cast<Eigen::Index>(v.real.size());
  if (expected >= 0 && size != expected) {
    fail(var, "has " + std::to_string(size) + " values, expected " + std::to_string(expected));
  }
  return Eigen::Map<const Eigen::VectorXd>(v.real.data(), size);
}

Eigen::VectorXd VariableLookup::finite_vector(const std::string& var, Eigen::Index expected) const {
  Eigen::VectorXd out = vector(var, expected);
  if (!out.allFinite()) fail(var, "holds a non-finite number");
  return out;
}

Eigen::VectorXd VariableLookup::optional_vector(const std::string& var, Eigen::Index expected) const {
  const Variable* v = find(var);
  if (v == nullptr) return {};
  if (v->kind == Variable::Kind::Double && v->real.empty()) return {};
  return vector(var, expected);
}

Eigen::MatrixXd VariableLookup::matrix(const std::string& var, Eigen::Index rows, Eigen::Index cols) const {
  const Variable& v = get(var, Variable::Kind::Double);
  const auto& d = v.dims;
  const bool shape_ok = d.size() == 2 && (rows < 0 || d[0] == rows) && (d[1] == cols || (d[0] == 0 && d[1] == 0));
  if (!shape_ok) {
    std::string got;
    for (std::size_t i = 0; i < d.size(); ++i) got += (i ? " x " : "") + std::to_string(d[i]);
    fail(var, "is " + got + ", expected " + (rows < 0 ? std::string("S") : std::to_string(rows)) + " x " +
                  std::to_string(cols));
  }
  Eigen::MatrixXd out = Eigen::Map<const Eigen::MatrixXd>(v.real.data(), d[0], d[0] == 0 ? cols : d[1]);
  if (!out.allFinite()) fail(var, "holds a non-finite number");
  return out;
}

std::vector<std::string> VariableLookup::rows(const std::string& var, Eigen::Index expected) const {
  auto r = get(var, Variable::Kind::Char).as_rows();
  // All rows empty (no units) is stored as a char matrix of no columns, which reads as no rows.
  if (static_cast<Eigen::Index>(r.size()) != expected && !r.empty()) {
    fail(var, "has " + std::to_string(r.size()) + " rows, expected " + std::to_string(expected));
  }
  r.resize(static_cast<std::size_t>(expected));
  return r;
}

}  // namespace rigdrive::sysid::mat5
