#include "rigdrive/svr/model_file.hpp"

#include "rigdrive/io/atomic_file.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rigdrive::svr {
namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void row(std::ostream& out, const char* key, const Eigen::VectorXd& v) {
  out << key;
  for (Eigen::Index k = 0; k < v.size(); ++k) out << ' ' << num(v(k));
  out << '\n';
}

class Reader {
 public:
  Reader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(source_ + ":" + std::to_string(line_) + ": " + what);
  }
  std::istringstream next(const std::string& key) {
    std::string text;
    if (!std::getline(in_, text)) {
      ++line_;
      fail("unexpected end of file, expected '" + key + "'");
    }
    ++line_;
    std::istringstream fields(text);
    std::string got;
    fields >> got;
    if (got != key) fail("expected '" + key + "', got '" + got + "'");
    return fields;
  }
  double number(std::istringstream& fields, const std::string& what) {
    std::string t;
    if (!(fields >> t)) fail("missing " + what);
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || !std::isfinite(v)) fail("malformed " + what + " '" + t + "'");
    return v;
  }
  Eigen::Index count(const std::string& key) {
    auto f = next(key);
    const double v = number(f, key);
    if (v < 0 || v != std::floor(v) || v > 1e9) fail(key + " must be a non-negative integer");
    return static_cast<Eigen::Index>(v);
  }
  Eigen::VectorXd vector(const std::string& key, Eigen::Index n) {
    auto f = next(key);
    Eigen::VectorXd v(n);
    for (Eigen::Index k = 0; k < n; ++k) v(k) = number(f, key + " entry " + std::to_string(k + 1));
    return v;
  }
  std::string word(const std::string& key) {
    auto f = next(key);
    std::string w;
    if (!(f >> w)) fail("missing value of '" + key + "'");
    return w;
  }
  std::istream& in() { return in_; }
  std::size_t& line() { return line_; }

 private:
  std::istream& in_;
  std::string source_;
  std::size_t line_ = 0;
};

}  // namespace

void write_model(std::ostream& out, const Model& m) {
  out << "rigdrive-svr-model 1\n";
  out << "kernel " << to_string(m.kernel.type) << '\n';
  out << "gamma " << num(m.kernel.gamma) << '\n';
  out << "coef0 " << num(m.kernel.coef0) << '\n';
  out << "degree " << m.kernel.degree << '\n';
  out << "loss_norm " << to_string(m.loss_norm) << '\n';
  out << "C " << num(m.C) << '\n';
  out << "epsilon " << num(m.epsilon) << '\n';
  out << "inputs " << m.n_inputs() << '\n';
  out << "outputs " << m.n_outputs() << '\n';
  out << "support_vectors " << m.n_support_vectors() << '\n';
  row(out, "mean", m.standardization.mean);
  row(out, "scale", m.standardization.scale);
  row(out, "bias", m.bias);
  out << "SV\n";
  for (Eigen::Index i = 0; i < m.n_support_vectors(); ++i) {
    for (Eigen::Index k = 0; k < m.n_outputs(); ++k) out << (k ? " " : "") << num(m.coefficients(i, k));
    for (Eigen::Index c = 0; c < m.n_inputs(); ++c) out << ' ' << num(m.support_vectors(i, c));
    out << '\n';
  }
}

void save_model(const std::string& path, const Model& model) {
  // Write beside, then rename: a crash never leaves a half-written model under the real name.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("cannot write model file '" + tmp + "'");
    write_model(out, model);
    out.flush();
    if (!out) throw std::runtime_error("error writing model file '" + tmp + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
}

Model read_model(std::istream& in, const std::string& source) {
  Reader r(in, source);
  {
    auto f = r.next("rigdrive-svr-model");
    std::string v;
    f >> v;
    if (v != "1") r.fail("unsupported model version '" + v + "' (this build reads version 1)");
  }
  Model m;
  try {
    m.kernel.type = parse_kernel_type(r.word("kernel"));
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  {
    auto f = r.next("gamma");
    m.kernel.gamma = r.number(f, "gamma");
  }
  {
    auto f = r.next("coef0");
    m.kernel.coef0 = r.number(f, "coef0");
  }
  m.kernel.degree = static_cast<int>(r.count("degree"));
  try {
    m.loss_norm = parse_loss_norm(r.word("loss_norm"));
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  {
    auto f = r.next("C");
    m.C = r.number(f, "C");
  }
  {
    auto f = r.next("epsilon");
    m.epsilon = r.number(f, "epsilon");
  }
  const Eigen::Index n = r.count("inputs"), d = r.count("outputs"), nsv = r.count("support_vectors");
  if (n == 0 || d == 0) r.fail("inputs and outputs must be at least 1");
  m.standardization.mean = r.vector("mean", n);
  m.standardization.scale = r.vector("scale", n);
  if ((m.standardization.scale.array() <= 0).any()) r.fail("scale entries must be > 0");
  m.bias = r.vector("bias", d);
  r.next("SV");
  m.coefficients.resize(nsv, d);
  m.support_vectors.resize(nsv, n);
  for (Eigen::Index i = 0; i < nsv; ++i) {
    std::string text;
    ++r.line();
    if (!std::getline(r.in(), text)) r.fail("unexpected end of file: " + std::to_string(nsv) + " support vectors announced");
    std::istringstream f(text);
    for (Eigen::Index k = 0; k < d; ++k) m.coefficients(i, k) = r.number(f, "Gamma entry " + std::to_string(k + 1));
    for (Eigen::Index c = 0; c < n; ++c) m.support_vectors(i, c) = r.number(f, "input " + std::to_string(c + 1));
    std::string extra;
    if (f >> extra) r.fail("more than " + std::to_string(d + n) + " numbers on a support-vector line");
  }
  return m;
}

Model load_model(const std::string& path) {
  io::require_regular_file(path);
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot open model file '" + path + "'");
  return read_model(in, path);
}

}  // namespace rigdrive::svr
