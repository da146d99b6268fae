#include "strategy_table.hpp"

#include "rigdrive/campaign/campaign_spec.hpp"
#include "rigdrive/control/forward_composite.hpp"
#include "rigdrive/control/frequency_wls.hpp"
#include "rigdrive/control/strategies.hpp"
#include "rigdrive/control/stretch_newton.hpp"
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
      // Damped Gauss-Newton steps through the forward model H, corrected by the last 6 plays'
      // secants (control/forward_composite.hpp): the variant that did best on the rough-road
      // trailer in bench_composite_iteration, with its defaults there (README).
      {"gauss-newton-secant", false, PsiUse::none, true,
       [](const StrategyInputs& in) -> S {
         const sysid::InverseFir& hinv = in.linear;
         control::GaussNewtonOptions g;
         g.residual_model = false;
         g.secants = 6;
         control::NonlinearOptions unused;  // no residual model; its window must still be causal
         unused.window = {.first_lag = -24, .last_lag = 0, .stride = 3};
         return std::make_unique<control::GaussNewtonForward>(
             in.forward->fir(), [&hinv](const signal::TimeHistory& e) { return hinv.apply(e); },
             control::TrainingSet(unused), g, in.log, "gauss-newton-secant");
       }},
      // The whole-record step solved per frequency through H, weighted toward the channels that
      // hold the max, its ridge adapted per play (control/frequency_wls.hpp), from linear
      // iteration's first drive; its defaults measured in bench_composite_iteration (fwls), its
      // options those of the campaign file's [frequency_wls].
      {"frequency-wls", false, PsiUse::none, true,
       [](const StrategyInputs& in) -> S {
         const sysid::InverseFir& hinv = in.linear;
         control::FrequencyWlsOptions o = in.frequency_wls;
         o.f_low_hz = in.band.f_low_hz;
         o.f_high_hz = in.band.f_high_hz;
         return std::make_unique<control::FrequencyWls>(
             in.forward->fir(), [&hinv](const signal::TimeHistory& e) { return hinv.apply(e); }, o, in.log);
       }},
      // frequency-wls's steps, and while max m_i is far above tau a pass through the error's worst
      // stretches before each of them, its Newton steps measured on short plays of the stretches
      // (control/stretch_newton.hpp); its defaults measured in bench_composite_iteration, its
      // options those of the campaign file's [stretch_newton].
      {"stretch-newton", false, PsiUse::none, true,
       [](const StrategyInputs& in) -> S {
         if (!in.short_rig) throw std::logic_error("stretch-newton needs the rig its short plays go to");
         const sysid::InverseFir& hinv = in.linear;
         const auto inverse = [&hinv](const signal::TimeHistory& e) { return hinv.apply(e); };
         control::FrequencyWlsOptions o = in.frequency_wls;
         o.f_low_hz = in.band.f_low_hz;
         o.f_high_hz = in.band.f_high_hz;
         auto whole = std::make_unique<control::FrequencyWls>(in.forward->fir(), inverse, o, in.log);
         return std::make_unique<control::StretchNewton>(*in.short_rig, inverse, std::move(whole), in.band, in.stretch_newton, in.log);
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
