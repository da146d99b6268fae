#pragma once
// Euclidean projection onto the probability simplex {z >= 0, sum z = 1} (sort-based, O(d log d)),
// used where the q = 1 and q = inf norms need it: the dual's optimality check and the bias set.

#include <algorithm>
#include <functional>
#include <vector>

namespace rigdrive::svr::detail {

// In place; `sorted` is scratch (kept by the caller so the solver's inner loop does not allocate).
inline void project_simplex_in_place(std::vector<double>& v, std::vector<double>& sorted) {
  sorted.assign(v.begin(), v.end());
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  double cum = 0, theta = 0;
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    cum += sorted[k];
    const double t = (cum - 1.0) / static_cast<double>(k + 1);
    if (k + 1 == sorted.size() || sorted[k + 1] <= t) {
      theta = t;
      break;
    }
  }
  for (auto& x : v) x = std::max(x - theta, 0.0);
}

inline std::vector<double> project_simplex(std::vector<double> v) {
  std::vector<double> sorted;
  project_simplex_in_place(v, sorted);
  return v;
}

}  // namespace rigdrive::svr::detail
