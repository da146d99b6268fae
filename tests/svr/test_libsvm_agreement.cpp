// d = 1 is epsilon-SVR: our SMO against LIBSVM (libsvm-dev, linked as a library) on the same
// data, kernel, C, eps, tolerance and cache.
//
// Documented tolerance: both solvers stop when the same gap m(alpha) - M(alpha) < tol, so each
// objective lies within O(tol) of the optimum and the two solutions agree to O(tol) in their
// predictions. We check |F_ours - F_libsvm| <= 10 tol |F| ... and predictions within 5 tol
// (relative to the target range) at tol = 1e-3, and tighter (objective 1e-6 relative,
// predictions 1e-4) at tol = 1e-6.
#include "rigdrive/svr/train.hpp"

#include "svr_test_data.hpp"

#include <libsvm/svm.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace rigdrive::svr {
namespace {

std::string libsvm_log;
void capture(const char* s) { libsvm_log += s; }

struct LibsvmRun {
  double objective = 0;
  Eigen::VectorXd predictions;
  int support_vectors = 0;
};

// Standardizes like the model does (population sd), so both see identical kernel inputs.
Eigen::MatrixXd standardize(const Eigen::MatrixXd& x, const Eigen::MatrixXd& ref) {
  const Eigen::RowVectorXd mean = ref.colwise().mean();
  const Eigen::RowVectorXd sd = ((ref.rowwise() - mean).array().square().colwise().mean()).sqrt();
  return (x.rowwise() - mean).array().rowwise() / sd.array();
}

LibsvmRun run_libsvm(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::MatrixXd& test_x, double gamma,
                     double C, double eps, double tol) {
  const int l = static_cast<int>(x.rows()), n = static_cast<int>(x.cols());
  std::vector<std::vector<svm_node>> nodes(static_cast<std::size_t>(l));
  std::vector<svm_node*> rows(static_cast<std::size_t>(l));
  std::vector<double> yy(y.data(), y.data() + l);
  for (int i = 0; i < l; ++i) {
    for (int k = 0; k < n; ++k) nodes[static_cast<std::size_t>(i)].push_back({k + 1, x(i, k)});
    nodes[static_cast<std::size_t>(i)].push_back({-1, 0.0});
    rows[static_cast<std::size_t>(i)] = nodes[static_cast<std::size_t>(i)].data();
  }
  svm_problem prob{l, yy.data(), rows.data()};
  svm_parameter param{};
  param.svm_type = EPSILON_SVR;
  param.kernel_type = RBF;
  param.gamma = gamma;
  param.C = C;
  param.p = eps;
  param.eps = tol;
  param.cache_size = 100;
  param.shrinking = 1;
  param.probability = 0;
  param.nr_weight = 0;
  EXPECT_EQ(svm_check_parameter(&prob, &param), nullptr);
  libsvm_log.clear();
  svm_set_print_string_function(capture);
  svm_model* model = svm_train(&prob, &param);
  LibsvmRun run;
  const auto pos = libsvm_log.find("obj = ");
  EXPECT_NE(pos, std::string::npos) << libsvm_log;
  run.objective = std::strtod(libsvm_log.c_str() + pos + 6, nullptr);
  run.support_vectors = svm_get_nr_sv(model);
  run.predictions.resize(test_x.rows());
  std::vector<svm_node> q(static_cast<std::size_t>(n + 1));
  for (Eigen::Index r = 0; r < test_x.rows(); ++r) {
    for (int k = 0; k < n; ++k) q[static_cast<std::size_t>(k)] = {k + 1, test_x(r, k)};
    q[static_cast<std::size_t>(n)] = {-1, 0.0};
    run.predictions(r) = svm_predict(model, q.data());
  }
  svm_free_and_destroy_model(&model);
  return run;
}

void compare(double tol, double objective_rel, double prediction_abs, bool shrinking) {
  const auto train_set = testing::make_dataset(400, 3, 1, 0.2, 11);
  const auto test_set = testing::make_dataset(200, 3, 1, 0.0, 12);
  const double gamma = 0.5, C = 2.0, eps = 0.1;
  const Eigen::MatrixXd zx = standardize(train_set.inputs, train_set.inputs);
  const Eigen::MatrixXd zt = standardize(test_set.inputs, train_set.inputs);
  const LibsvmRun ref = run_libsvm(zx, train_set.targets.col(0), zt, gamma, C, eps, tol);

  TrainOptions o;
  o.C = C;
  o.epsilon = eps;
  o.kernel = Kernel{KernelType::rbf, gamma};
  o.smo.tolerance = tol;
  o.smo.shrinking = shrinking;
  TrainReport rep;
  const Model m = train(train_set.inputs, train_set.targets, o, &rep);
  ASSERT_TRUE(rep.converged);
  EXPECT_NEAR(rep.dual_objective, ref.objective, objective_rel * std::abs(ref.objective))
      << "ours " << rep.dual_objective << " libsvm " << ref.objective;
  const Eigen::VectorXd ours = m.predict_rows(test_set.inputs).col(0);
  EXPECT_LT((ours - ref.predictions).cwiseAbs().maxCoeff(), prediction_abs);
  EXPECT_NEAR(static_cast<double>(rep.support_vectors), ref.support_vectors, 0.03 * ref.support_vectors + 2);
}

TEST(SvrLibsvmAgreement, LibsvmDefaultTolerance) { compare(1e-3, 1e-3, 5e-3, true); }
TEST(SvrLibsvmAgreement, TightTolerance) { compare(1e-6, 1e-6, 1e-4, true); }
TEST(SvrLibsvmAgreement, TightToleranceWithoutShrinking) { compare(1e-6, 1e-6, 1e-4, false); }

}  // namespace
}  // namespace rigdrive::svr
