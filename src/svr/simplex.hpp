#pragma once
// Euclidean projection onto the probability simplex {z >= 0, sum z = 1} (sort-based, O(d log d)),
// used where the q = 1 and q = inf norms need it: the dual's optimality check and the bias set.

#include <algorithm>
#include <functional>
#include <vector>

namespace rigdrive::svr::detail {

inline std::vector<double> project_simplex(std::vector<double> v) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end(), std::greater<>());
  double cum = 0, theta = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    cum += s[k];
    const double t = (cum - 1.0) / static_cast<double>(k + 1);
    if (k + 1 == s.size() || s[k + 1] <= t) {
      theta = t;
      break;
    }
  }
  for (auto& x : v) x = std::max(x - theta, 0.0);
  return v;
}

}  // namespace rigdrive::svr::detail
