#include "rigdrive/svr/libsvm_format.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/quoted.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace rigdrive::svr {
namespace {

[[noreturn]] void fail(const std::string& source, std::size_t line, const std::string& what) {
  throw std::invalid_argument(source + ":" + std::to_string(line) + ": " + what);
}

double number(const std::string& text, const std::string& source, std::size_t line, const char* what) {
  if (text.empty()) fail(source, line, std::string("empty ") + what);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE)
    fail(source, line, std::string("malformed ") + what + " " + io::quoted_bytes(text));
  if (!std::isfinite(v)) fail(source, line, std::string(what) + " " + io::quoted_bytes(text) + " is NaN or Inf");
  return v;
}

}  // namespace

LabelledSet read_libsvm(std::istream& in, const std::string& source, Eigen::Index n_inputs) {
  std::vector<std::vector<double>> targets;
  std::vector<std::vector<std::pair<long, double>>> features;
  std::vector<std::size_t> line_of;
  std::string text;
  std::size_t line = 0;
  long max_index = 0;
  std::size_t max_index_line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    std::istringstream fields(text);
    std::string field;
    if (!(fields >> field) || field[0] == '#') continue;
    std::vector<double> t;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = field.find(',', start);
      t.push_back(number(field.substr(start, comma - start), source, line, "target"));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (!targets.empty() && t.size() != targets.front().size())
      fail(source, line, std::to_string(t.size()) + " targets, but line " + std::to_string(line_of.front()) + " has " +
                             std::to_string(targets.front().size()));
    std::vector<std::pair<long, double>> f;
    long previous = 0;
    while (fields >> field) {
      if (field[0] == '#') break;
      const std::size_t colon = field.find(':');
      if (colon == std::string::npos) fail(source, line, "expected index:value, got " + io::quoted_bytes(field));
      const std::string idx = field.substr(0, colon);
      char* end = nullptr;
      const long index = std::strtol(idx.c_str(), &end, 10);
      if (idx.empty() || end != idx.c_str() + idx.size() || index < 1)
        fail(source, line, "malformed feature index " + io::quoted_bytes(idx) + " (1-based integers)");
      if (index <= previous) fail(source, line, "feature indices must ascend (" + io::quoted_bytes(field) + ")");
      if (index > max_feature_index)
        fail(source, line, "feature index " + io::quoted_bytes(idx) + " is beyond the " + std::to_string(max_feature_index) +
                               " inputs the SVR takes (it stores every input of every sample)");
      if (n_inputs > 0 && index > n_inputs)
        fail(source, line, "feature index " + std::to_string(index) + " exceeds the " + std::to_string(n_inputs) +
                               " inputs expected");
      previous = index;
      f.emplace_back(index, number(field.substr(colon + 1), source, line, "feature value"));
    }
    if (previous > max_index) {
      max_index = previous;
      max_index_line = line;
    }
    targets.push_back(std::move(t));
    features.push_back(std::move(f));
    line_of.push_back(line);
  }
  if (targets.empty()) throw std::invalid_argument(source + ": no samples");
  const Eigen::Index n = n_inputs > 0 ? n_inputs : max_index;
  if (n == 0) throw std::invalid_argument(source + ": no features on any line");
  if (static_cast<double>(n) * static_cast<double>(targets.size()) > max_dense_values) {
    fail(source, max_index_line, "feature index " + std::to_string(n) + " on this line makes " +
                                     std::to_string(targets.size()) + " samples x " + std::to_string(n) +
                                     " inputs, more than the " + std::to_string(static_cast<long long>(max_dense_values)) +
                                     " values the SVR stores densely");
  }
  LabelledSet set{Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(targets.size()), n),
                  Eigen::MatrixXd(static_cast<Eigen::Index>(targets.size()), static_cast<Eigen::Index>(targets.front().size()))};
  for (std::size_t r = 0; r < targets.size(); ++r) {
    for (std::size_t k = 0; k < targets[r].size(); ++k)
      set.targets(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = targets[r][k];
    for (const auto& [index, value] : features[r]) set.inputs(static_cast<Eigen::Index>(r), index - 1) = value;
  }
  return set;
}

LabelledSet read_libsvm_file(const std::string& path, Eigen::Index n_inputs) {
  io::require_regular_file(path);
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot open data file '" + path + "'");
  return read_libsvm(in, path, n_inputs);
}

void write_libsvm(std::ostream& out, const LabelledSet& set) {
  char buf[64];
  for (Eigen::Index r = 0; r < set.inputs.rows(); ++r) {
    for (Eigen::Index k = 0; k < set.targets.cols(); ++k) {
      std::snprintf(buf, sizeof buf, "%s%.17g", k ? "," : "", set.targets(r, k));
      out << buf;
    }
    for (Eigen::Index c = 0; c < set.inputs.cols(); ++c) {
      if (set.inputs(r, c) == 0) continue;
      std::snprintf(buf, sizeof buf, " %ld:%.17g", static_cast<long>(c + 1), set.inputs(r, c));
      out << buf;
    }
    out << '\n';
  }
}

}  // namespace rigdrive::svr
