// LIBSVM-format datasets (with the comma-separated multi-target extension) and the model file.
#include "rigdrive/svr/libsvm_format.hpp"
#include "rigdrive/svr/model_file.hpp"
#include "rigdrive/svr/train.hpp"

#include "svr_test_data.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>

namespace rigdrive::svr {
namespace {

TEST(SvrLibsvmFormat, ReadsSparseLinesAndMultiTargets) {
  std::istringstream in("# comment\n1.5 1:0.5 3:-2\n\n-0.25 2:1e-3\n");
  const LabelledSet s = read_libsvm(in, "mem");
  ASSERT_EQ(s.inputs.rows(), 2);
  ASSERT_EQ(s.inputs.cols(), 3);
  EXPECT_DOUBLE_EQ(s.targets(0, 0), 1.5);
  EXPECT_DOUBLE_EQ(s.inputs(0, 2), -2.0);
  EXPECT_DOUBLE_EQ(s.inputs(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(s.inputs(1, 1), 1e-3);
  std::istringstream multi("0.5,-1,2 1:1\n1,2,3 2:4\n");
  const LabelledSet m = read_libsvm(multi, "mem");
  ASSERT_EQ(m.targets.cols(), 3);
  EXPECT_DOUBLE_EQ(m.targets(1, 2), 3.0);
  std::ostringstream out;
  write_libsvm(out, m);
  std::istringstream back(out.str());
  const LabelledSet r = read_libsvm(back, "mem", 2);
  EXPECT_EQ(r.inputs, m.inputs);
  EXPECT_EQ(r.targets, m.targets);
}

void expect_line_error(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  try {
    read_libsvm(in, "data.txt");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(SvrLibsvmFormat, MalformedLinesNameTheLine) {
  expect_line_error("1 1:0.5\n2 1:abc\n", "data.txt:2: malformed feature value 'abc'");
  expect_line_error("1 1:0.5\nx 1:1\n", "data.txt:2: malformed target 'x'");
  expect_line_error("1 1:0.5\n2 0:1\n", "data.txt:2: malformed feature index '0'");
  expect_line_error("1 2:0.5 1:1\n", "data.txt:1: feature indices must ascend");
  expect_line_error("1 1:0.5\n2 1:nan\n", "data.txt:2: feature value 'nan' is NaN or Inf");
  expect_line_error("1,2 1:0.5\n2 1:1\n", "data.txt:2: 1 targets, but line 1 has 2");
  expect_line_error("1 0.5\n", "data.txt:1: expected index:value");
  expect_line_error("# nothing\n", "data.txt: no samples");
}

TEST(SvrModelFile, RoundTripIsExact) {
  const auto ds = testing::make_dataset(80, 3, 2, 0.1, 3);
  TrainOptions o;
  o.kernel = Kernel{KernelType::polynomial, 0.5, 1.0, 2};
  o.loss_norm = LossNorm::two;
  const Model m = train(ds.inputs, ds.targets, o);
  std::stringstream io;
  write_model(io, m);
  const Model r = read_model(io, "mem");
  EXPECT_EQ(r.kernel.type, m.kernel.type);
  EXPECT_EQ(r.kernel.degree, 2);
  EXPECT_EQ(r.coefficients, m.coefficients);
  EXPECT_EQ(r.support_vectors, m.support_vectors);
  EXPECT_EQ(r.bias, m.bias);
  const Eigen::Vector3d x(0.1, 0.2, -0.3);
  EXPECT_EQ(r.predict(x), m.predict(x));
}

TEST(SvrModelFile, MalformedModelNamesTheLine) {
  std::istringstream in("rigdrive-svr-model 1\nkernel sigmoid\n");
  try {
    read_model(in, "m.svr");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("m.svr:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sigmoid"), std::string::npos) << e.what();
  }
  std::istringstream v2("rigdrive-svr-model 2\n");
  EXPECT_THROW(read_model(v2, "m.svr"), std::invalid_argument);
}

}  // namespace
}  // namespace rigdrive::svr
