#pragma once
// Typed access to the variables of a decoded MAT v5 file (mat5.hpp), for the readers of the
// model files (sysid/model_file, limits/forward_model_file, control/composite_file): every
// failure names the file and the variable, "hinv.mat: model variable 'kmax' is missing".

#include "rigdrive/sysid/mat5.hpp"

#include <Eigen/Core>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace rigdrive::sysid::mat5 {

class VariableLookup {
 public:
  // `file` and `what` ("model variable", "forward model variable") open every message.
  VariableLookup(std::vector<Variable> variables, std::string file, std::string what = "model variable");

  [[noreturn]] void fail(const std::string& var, const std::string& why) const;
  const std::string& file() const { return file_; }

  bool has(const std::string& var) const { return vars_.count(var) != 0; }
  const Variable* find(const std::string& var) const;  // nullptr when absent
  const Variable& get(const std::string& var, Variable::Kind kind) const;

  std::string text(const std::string& var) const;      // one line of text
  double scalar(const std::string& var) const;         // not NaN; +-Inf allowed (a loss norm may be)
  double finite(const std::string& var) const;
  long long integer(const std::string& var) const;
  // A format version that must be `supported`: the one check every versioned reader makes, with
  // one message ("is 3; this rigdrive reads version 2").
  int format_version(const std::string& var, int supported) const;
  // The dims of a double array of up to three dimensions, padded with 1 (MATLAB drops trailing
  // singleton dimensions: one lag reads as a matrix); fails "is not <layout>" unless all >= 1.
  std::array<Eigen::Index, 3> dims3(const std::string& var, const std::string& layout) const;
  // `expected` < 0: any length. vector() returns the values as stored; finite_vector() refuses
  // NaN and Inf; optional_vector() is empty when the variable is absent or empty (a field unknown
  // when the file was written), else vector().
  Eigen::VectorXd vector(const std::string& var, Eigen::Index expected) const;
  Eigen::VectorXd finite_vector(const std::string& var, Eigen::Index expected) const;
  Eigen::VectorXd optional_vector(const std::string& var, Eigen::Index expected) const;
  // A rows x cols matrix of finite numbers; rows < 0 takes any row count (0 x 0 reads as 0 rows).
  Eigen::MatrixXd matrix(const std::string& var, Eigen::Index rows, Eigen::Index cols) const;
  // `expected` rows of a char matrix; no rows at all (names or units not written) reads as
  // `expected` empty strings.
  std::vector<std::string> rows(const std::string& var, Eigen::Index expected) const;

 private:
  std::map<std::string, Variable> vars_;
  std::string file_, what_;
};

}  // namespace rigdrive::sysid::mat5
