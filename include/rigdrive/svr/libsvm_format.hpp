#pragma once
// Datasets in LIBSVM's text format, the lingua franca of SVM tools, so the same file can be fed
// to `rigdrive svr`, LIBSVM's svm-train and scikit-learn's load_svmlight_file:
//
//   <target> <index>:<value> <index>:<value> ...        one sample per line
//
// Indices are 1-based and ascending; absent indices are 0. Blank lines and lines starting with
// '#' are skipped. Extension for d > 1 outputs: the targets are comma-separated with no spaces,
//   0.5,-1.25,3 1:0.1 2:0.7
// and every line must have the same number of targets.

#include <Eigen/Core>

#include <iosfwd>
#include <string>

namespace rigdrive::svr {

struct LabelledSet {
  Eigen::MatrixXd inputs;   // samples x n_inputs
  Eigen::MatrixXd targets;  // samples x d
};

// The inputs are stored densely (samples x n_inputs), as the SVR uses them: an index above
// max_feature_index, or a file whose largest index would make more than max_dense_values
// values, is refused naming the line, before anything that size is allocated.
inline constexpr long max_feature_index = 100'000;
inline constexpr double max_dense_values = 1e8;  // 800 MB of doubles

// n_inputs = 0: the largest index seen. A larger index than a given n_inputs is an error.
// Throws std::invalid_argument naming `source` and the line for any malformed line.
LabelledSet read_libsvm(std::istream& in, const std::string& source, Eigen::Index n_inputs = 0);
LabelledSet read_libsvm_file(const std::string& path, Eigen::Index n_inputs = 0);
void write_libsvm(std::ostream& out, const LabelledSet& set);

}  // namespace rigdrive::svr
