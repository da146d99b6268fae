#include "working_set.hpp"

#include "first_order.hpp"
#include "smo_step.hpp"

namespace rigdrive::svr::detail {

void WorkingSetSelection::update_gradient(const float* Ki, const float* Kj, const double* delta) {
  detail::update_gradient(state_, Ki, Kj, delta);
}

Eigen::VectorXd WorkingSetSelection::bias() const { return per_output_bias(state_); }

}  // namespace rigdrive::svr::detail
