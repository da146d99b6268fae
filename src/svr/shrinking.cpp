#include "shrinking.hpp"

#include <vector>

namespace rigdrive::svr::detail {

void shrink(SmoState& s, const AxisRates& rates) {
  std::vector<Index> keep;
  keep.reserve(s.active.size());
  for (const Index i : s.active) {
    bool out = s.norm(i) == 0 || s.at_bound(i);
    for (Index k = 0; out && k < s.d; ++k) {
      const auto ik = static_cast<std::size_t>(i * s.d + k);
      out = rates.up[ik] < rates.mindn[static_cast<std::size_t>(k)] && rates.dn[ik] > rates.maxup[static_cast<std::size_t>(k)];
    }
    if (out) {
      s.is_active[static_cast<std::size_t>(i)] = false;
    } else {
      keep.push_back(i);
    }
  }
  if (keep.size() >= 2) {
    s.active.swap(keep);
    s.cache->shrink_active_set(s.active);
  } else {
    for (const Index i : s.active) s.is_active[static_cast<std::size_t>(i)] = true;
  }
}

}  // namespace rigdrive::svr::detail
