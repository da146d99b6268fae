#include "strategy_table.hpp"

#include "rigdrive/campaign/campaign_spec.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/limits/forward_correction.hpp"

#include <stdexcept>

namespace rigdrive::campaign {

const std::vector<StrategyKind>& strategy_table() {
  using S = std::unique_ptr<control::Strategy>;
  static const std::vector<StrategyKind> table = {
      {"frf-linear", true, PsiUse::none, false,
       [](const StrategyInputs& in) -> S {
         const sysid::InverseFir& frf = in.frf;
         return std::make_unique<control::LinearIteration>([&frf](const signal::TimeHistory& e) { return frf.apply(e); },
                                                           in.weights, "FRF linear");
       }},
      {"linear", false, PsiUse::none, false,
       [](const StrategyInputs& in) -> S {
         const sysid::InverseFir& hinv = in.linear;
         return std::make_unique<control::LinearIteration>([&hinv](const signal::TimeHistory& e) { return hinv.apply(e); },
                                                           in.weights, "linear");
       }},
      {"predict-correct", false, PsiUse::required, false,
       [](const StrategyInputs& in) -> S { return std::make_unique<control::PredictCorrect>(in.composite, in.weights); }},
      // Its correction's linear part through the forward model (limits/forward_correction.hpp).
      {"predict-correct-forward", false, PsiUse::if_enabled, true,
       [](const StrategyInputs& in) -> S {
         return std::make_unique<control::PredictCorrect>(in.composite, in.weights,
                                                          limits::forward_correction(*in.forward, in.desired, in.forward_solve),
                                                          "predict-correct-forward");
       }},
      {"observe-adapt", false, PsiUse::required, false,
       [](const StrategyInputs& in) -> S { return std::make_unique<control::ObserveAdapt>(in.composite, in.d0, in.log); }},
      {"observe-adapt-diff", false, PsiUse::required, false,
       [](const StrategyInputs& in) -> S {
         return std::make_unique<control::ObserveAdapt>(in.composite, in.d0, in.log, control::AdaptUpdate::model_difference);
       }},
  };
  return table;
}

const StrategyKind& strategy_kind(const std::string& key) {
  for (const auto& k : strategy_table()) {
    if (k.key == key) return k;
  }
  std::string list;
  for (const auto& k : strategy_table()) list += (list.empty() ? "" : ", ") + k.key;
  throw std::invalid_argument("unknown strategy \"" + key + "\" (known: " + list + ")");
}

const std::vector<std::string>& strategy_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& s : strategy_table()) k.push_back(s.key);
    return k;
  }();
  return keys;
}

}  // namespace rigdrive::campaign
