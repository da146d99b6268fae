#pragma once
// The final phase for p = 1 and infinity (d > 1): every selection projects each row on its
// optimality set (faces and boxes, closed forms, bias_set.hpp). The per-output averages of
// per_output_bias() can sit twice as far from the worst set as need be, so the pairs are steered
// from the b that minimises the gap (gap_bias.hpp): for p = infinity from the start (steered by
// the averages it crawled), for p = 1 once the averages stall or every pair they offer refuses
// (p = 1 certifies as fast by the averages where they work). Where the worst rows have no partner
// along their own steepest directions, the pair whose sets lie farthest apart. No partner bound
// is proved here; tested against Ipopt. Private to the SMO solver.

#include "bias_steering.hpp"

namespace rigdrive::svr::detail {

class PolyhedralSelection final : public BiasSteering {
 public:
  PolyhedralSelection(SmoState& state, double tolerance, const RefusedPairs& refused);
  double select(WorkingPair& pair) override;
  // p = 1 steered by the averages: the gap-minimising b takes over after l + 100 steps of crawl.
  Rescue on_crawl(std::int64_t crawl, std::int64_t iteration) override;
  Rescue rescue() override;

 private:
  enum class Steering { by_averages, by_gap_minimum };
  Steering steering_;
};

}  // namespace rigdrive::svr::detail
