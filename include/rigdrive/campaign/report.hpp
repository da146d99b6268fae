#pragma once
// The campaign report: one self-contained HTML page of SVG plots a rig engineer reads at a
// glance: the impulse responses of Hinv (paper Figs. 13-15), m_i per iteration for each
// strategy, the pseudo-damage ratio per channel per iteration and the level crossings desired vs
// achieved, the noise run's coherence, desired vs achieved time histories (a window around the largest desired peak) and
// their PSDs. Beside it, the campaign's text results: the m_i table of the progress log and
// iterations.csv.

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/sysid/frf.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"

#include <fstream>
#include <string>
#include <vector>

namespace rigdrive::campaign {

// A strategy's iterations; a strategy whose first drive could not play has no steps, and its
// stop_reason says why.
struct ReportRun {
  std::string name;
  const control::IterationResult* result;
};

struct ReportInput {
  const signal::TimeHistory& desired;
  const sysid::InverseFir& linear_model;
  const sysid::InverseFir& frf_model;
  std::vector<ReportRun> runs;
  const sysid::FrfEstimate* coherence = nullptr;  // the noise run's, plotted when given
};

void write_report(const std::string& path, const ReportInput& input);

// max m_i per iteration, one column per strategy ('*' marks a rejected drive), then each
// strategy's best and why it stopped; as printed at the end of a campaign.
std::string iteration_table(const std::vector<ReportRun>& runs, double tau, int max_iterations);

// iterations.csv: one line per iteration and strategy with the short plays the strategy made for
// it and their rig seconds (stretch-newton's; else 0), m_i and the damage ratio of each response
// channel, written as each iteration ends (a stopped campaign keeps what it played).
class IterationCsv {
 public:
  // The header names the channels of `desired`.
  IterationCsv(const std::string& path, const signal::TimeHistory& desired);
  void add(const std::string& strategy_key, const control::IterationStep& step);

 private:
  std::ofstream out_;
};

}  // namespace rigdrive::campaign
