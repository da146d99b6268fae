// rigdrive compare DESIRED ACHIEVED [--csv] [--b 3,5,8] [--max-lag S] [--gate F]
//                  [--residue half|repeated] [--levels N] [--crossings]
// How well one record replicates another, per channel, as a durability engineer judges it:
// RMS ratio, m_i, peak ratios, correlation, pseudo-damage ratios (rainflow, ASTM E1049-85) and
// level crossings. Any two files (RPC III or CSV): the achieved one is resampled to the desired
// one's rate when they differ, channels are matched by name (by position when the names differ),
// and the two are aligned by the lag that maximizes their cross-correlation, which is printed.

#include "command.hpp"
#include "history_file.hpp"

#include "rigdrive/signal/alignment.hpp"
#include "rigdrive/signal/damage.hpp"
#include "rigdrive/signal/filter.hpp"
#include "rigdrive/signal/replication.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using rigdrive::signal::TimeHistory;

struct CompareArgs {
  std::string desired, achieved;
  bool csv = false;
  std::string exponents = "3,5,8";
  double max_lag_s = 1.0;
  double gate = 0.0;
  std::string residue = "half";
  long levels = 21;
  bool crossings = false;
};

// The achieved channels in the desired one's order: by name when every desired name is there,
// else by position when the counts agree.
TimeHistory match_channels(const TimeHistory& desired, const TimeHistory& achieved, bool& by_name) {
  std::vector<Eigen::Index> which;
  std::string missing;
  for (Eigen::Index c = 0; c < desired.channels(); ++c) {
    const Eigen::Index k = achieved.find_channel(desired.info(c).name);
    if (k < 0) missing += (missing.empty() ? "" : ", ") + desired.info(c).name;
    which.push_back(k);
  }
  by_name = missing.empty();
  if (by_name) return achieved.select_channels(which);
  if (achieved.channels() != desired.channels()) {
    throw std::invalid_argument("achieved file lacks desired channel(s) " + missing + " and has " +
                                std::to_string(achieved.channels()) + " channels against " +
                                std::to_string(desired.channels()) + ": cannot match them by position either");
  }
  return achieved;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

int run_compare(const CompareArgs& a) {
  using namespace rigdrive::signal;
  ReplicationOptions o;
  o.exponents = parse_damage_exponents(a.exponents);
  if (!(a.max_lag_s >= 0.0) || !std::isfinite(a.max_lag_s)) throw std::invalid_argument("--max-lag must be >= 0 seconds");
  if (!(a.gate >= 0.0 && a.gate < 1.0)) throw std::invalid_argument("--gate must lie in [0, 1) (a fraction of each desired channel's range)");
  o.gate_fraction = a.gate;
  if (a.residue == "half") {
    o.residue = RainflowResidue::HalfCycles;
  } else if (a.residue == "repeated") {
    o.residue = RainflowResidue::Repeated;
  } else {
    throw std::invalid_argument("--residue must be half or repeated, got '" + a.residue + "'");
  }
  if (a.levels < 1) throw std::invalid_argument("--levels must be at least 1");
  o.crossing_levels = a.levels;

  const TimeHistory desired = rigdrive::cli::read_history_file("compare", a.desired);
  TimeHistory achieved = rigdrive::cli::read_history_file("compare", a.achieved);
  if (desired.samples() < 2 || achieved.samples() < 2) throw std::invalid_argument("both files need at least two samples");
  const double achieved_rate = achieved.sample_rate();
  const bool resampled = std::abs(achieved_rate - desired.sample_rate()) > 1e-9 * desired.sample_rate();
  if (resampled) achieved = resample(achieved, desired.sample_rate());
  bool by_name = false;
  achieved = match_channels(desired, achieved, by_name);
  const auto max_lag = static_cast<Eigen::Index>(std::llround(a.max_lag_s * desired.sample_rate()));
  const Alignment al = align(desired.data(), achieved.data(), max_lag);
  if (al.samples < 2) throw std::invalid_argument("the records overlap in fewer than two samples at the lag found");
  const Eigen::MatrixXd d = desired.data().middleRows(al.desired_first, al.samples);
  const Eigen::MatrixXd ach = achieved.data().middleRows(al.achieved_first, al.samples);
  const auto rep = compare_replication(d, ach, o);
  const double fs = desired.sample_rate();

  if (a.csv) {
    std::printf("channel,unit,lag_samples,lag_s,rms_desired,rms_achieved,rms_ratio,m,max_ratio,min_ratio,correlation");
    for (const double b : o.exponents) std::printf(",damage_ratio_b%s", fmt(b).c_str());
    std::printf(",mean_crossings_desired,mean_crossings_achieved\n");
    for (Eigen::Index c = 0; c < desired.channels(); ++c) {
      const auto& r = rep[static_cast<std::size_t>(c)];
      std::printf("%s,%s,%lld,%s,%s,%s,%s,%s,%s,%s,%s", desired.info(c).name.c_str(), desired.info(c).unit.c_str(),
                  static_cast<long long>(al.lag), fmt(static_cast<double>(al.lag) / fs).c_str(), fmt(r.rms_desired).c_str(),
                  fmt(r.rms_achieved).c_str(), fmt(r.rms_ratio).c_str(), fmt(r.error_ratio).c_str(), fmt(r.max_ratio).c_str(),
                  fmt(r.min_ratio).c_str(), fmt(r.correlation).c_str());
      for (Eigen::Index e = 0; e < r.damage_ratio.size(); ++e) std::printf(",%s", fmt(r.damage_ratio[e]).c_str());
      std::printf(",%s,%s\n", fmt(r.mean_crossings_desired).c_str(), fmt(r.mean_crossings_achieved).c_str());
    }
    if (a.crossings) {
      std::printf("\nchannel,level,crossings_desired,crossings_achieved\n");
      for (Eigen::Index c = 0; c < desired.channels(); ++c) {
        const auto& r = rep[static_cast<std::size_t>(c)];
        for (Eigen::Index l = 0; l < r.levels.size(); ++l) {
          std::printf("%s,%s,%s,%s\n", desired.info(c).name.c_str(), fmt(r.levels[l]).c_str(),
                      fmt(r.crossings_desired[l]).c_str(), fmt(r.crossings_achieved[l]).c_str());
        }
      }
    }
    return 0;
  }
  std::printf("desired   %s: %lld channels, %lld samples at %g Hz\n", a.desired.c_str(),
              static_cast<long long>(desired.channels()), static_cast<long long>(desired.samples()), fs);
  std::printf("achieved  %s: %lld channels, %lld samples at %g Hz%s\n", a.achieved.c_str(),
              static_cast<long long>(achieved.channels()), static_cast<long long>(achieved.samples()), achieved_rate,
              resampled ? (", resampled to " + fmt(fs) + " Hz").c_str() : "");
  std::printf("channels  matched by %s\n", by_name ? "name" : "position (names differ)");
  std::printf("lag       %+lld samples (%+.6g s): achieved(k %+lld) lines up with desired(k); searched +-%lld samples, "
              "mean correlation %.4f\n",
              static_cast<long long>(al.lag), static_cast<double>(al.lag) / fs, static_cast<long long>(al.lag),
              static_cast<long long>(max_lag), al.correlation);
  std::printf("compared  %lld samples (%.6g s); rainflow per ASTM E1049-85, residue %s, gate %g of each desired range\n\n",
              static_cast<long long>(al.samples), static_cast<double>(al.samples) / fs,
              o.residue == RainflowResidue::HalfCycles ? "as half cycles" : "closed (repeated history)", o.gate_fraction);
  std::printf("%-20s %-8s %10s %8s %8s %8s %8s", "channel", "unit", "rms_ratio", "m", "max", "min", "corr");
  for (const double b : o.exponents) std::printf(" %9s", ("D b=" + fmt(b)).c_str());
  std::printf(" %17s\n", "mean-x des/ach");
  for (Eigen::Index c = 0; c < desired.channels(); ++c) {
    const auto& r = rep[static_cast<std::size_t>(c)];
    std::printf("%-20s %-8s %10.4f %8.4f %8.4f %8.4f %8.4f", desired.info(c).name.c_str(), desired.info(c).unit.c_str(),
                r.rms_ratio, r.error_ratio, r.max_ratio, r.min_ratio, r.correlation);
    for (Eigen::Index e = 0; e < r.damage_ratio.size(); ++e) std::printf(" %9.4f", r.damage_ratio[e]);
    std::printf(" %8.0f/%-8.0f\n", r.mean_crossings_desired, r.mean_crossings_achieved);
  }
  std::printf("\n(ratios achieved / desired; m = RMS(desired - achieved) / RMS(desired); D = pseudo-damage sum n S^b;\n"
              " mean-x = up-crossings of the desired channel's mean)\n");
  if (a.crossings) {
    for (Eigen::Index c = 0; c < desired.channels(); ++c) {
      const auto& r = rep[static_cast<std::size_t>(c)];
      std::printf("\nlevel crossings of %s (up-crossings per level)\n%14s %10s %10s\n", desired.info(c).name.c_str(), "level",
                  "desired", "achieved");
      for (Eigen::Index l = 0; l < r.levels.size(); ++l) {
        std::printf("%14.6g %10.0f %10.0f\n", r.levels[l], r.crossings_desired[l], r.crossings_achieved[l]);
      }
    }
  }
  return 0;
}

rigdrive::cli::Runner setup_compare(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  app.add_option("DESIRED", args->desired, "desired (reference) record: RPC III or .csv")->required();
  app.add_option("ACHIEVED", args->achieved, "achieved record: RPC III or .csv, any rate")->required();
  app.add_flag("--csv", args->csv, "print the table as CSV, one row per channel, for scripts");
  app.add_option("--b", args->exponents, "Basquin exponents of the pseudo-damage ratios, comma separated")
      ->capture_default_str();
  app.add_option("--max-lag", args->max_lag_s, "lag search window, +- seconds (0: no alignment)")->capture_default_str();
  app.add_option("--gate", args->gate, "rainflow hysteresis gate, fraction of each desired channel's range")
      ->capture_default_str();
  app.add_option("--residue", args->residue, "rainflow residue: half (ASTM E1049 5.4.4) or repeated (5.4.5)")
      ->capture_default_str();
  app.add_option("--levels", args->levels, "level-crossing levels spanning each desired channel's range")
      ->capture_default_str();
  app.add_flag("--crossings", args->crossings, "also print the level-crossing spectra, desired vs achieved");
  return [args] { return run_compare(*args); };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("compare", "Compare an achieved record with its desired one: m_i, damage ratios, crossings", setup_compare);
