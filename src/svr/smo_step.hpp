#pragma once
// One SMO step: the pair (i, j) moves to the minimum of its subproblem (pair_step.hpp), which
// keeps sum_i G_i = 0, and the gradient follows. Private to the solver.

#include "smo_state.hpp"
#include "working_set.hpp"

namespace rigdrive::svr::detail {

// Moves the pair and has `selection` update the gradient. True when the step made progress: a
// decrease above rounding, and in the final phase (`judge_by_violation`) not a billion times below
// what the pair's first-order violation promised (a step blocked by a ball: a crawl along it).
bool take_step(SmoState& state, const WorkingPair& pair, bool judge_by_violation, WorkingSetSelection& selection);

// g_t += (K_it - K_jt) delta on the active rows.
void update_gradient(SmoState& state, const float* Ki, const float* Kj, const double* delta);

}  // namespace rigdrive::svr::detail
