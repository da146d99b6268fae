#pragma once
// The norms of vector-valued SVR. The loss is | ||y - yhat||_p |_eps; the dual carries
// eps ||Gamma_i||_q and the box ||Gamma_i||_q <= C with 1/p + 1/q = 1. Only p = 1, 2, infinity
// are supported (their dual norms are cheap and their proximal maps closed form).

#include <Eigen/Core>

#include <string>
#include <string_view>

namespace rigdrive::svr {

// The loss norm p. Its dual q: two -> two, one -> infinity, infinity -> one.
enum class LossNorm { one, two, infinity };

// q-norm of the dual variable, for the loss norm p.
double dual_norm(const double* v, Eigen::Index d, LossNorm p);
// p-norm of a residual.
double loss_norm(const double* v, Eigen::Index d, LossNorm p);

// Directional derivative of the dual norm ||.||_q at g along direction dir.
double dual_norm_directional(const double* g, const double* dir, Eigen::Index d, LossNorm p);

// argmin_u 1/2 ||u - c||^2 + lambda ||u||_q  subject to ||u||_q <= radius (closed form).
void prox_dual_norm_ball(const double* c, Eigen::Index d, double lambda, double radius, LossNorm p,
                         double* u);

// Parses "1", "2", "inf" / "infinity"; anything else throws std::invalid_argument saying which
// values are supported.
LossNorm parse_loss_norm(std::string_view text);
std::string_view to_string(LossNorm p);
// Checks a numeric p (from an API or a command line): 1, 2 or +inf, else throws.
LossNorm loss_norm_from_number(double p);

}  // namespace rigdrive::svr
