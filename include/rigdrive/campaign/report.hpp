#pragma once
// The campaign report: one self-contained HTML page of SVG plots a rig engineer reads at a
// glance: the impulse responses of Hinv (paper Figs. 13-15), m_i per iteration for each
// strategy, the pseudo-damage ratio per channel per iteration and the level crossings desired vs
// achieved, the noise run's coherence, desired vs achieved time histories (a window around the largest desired peak) and
// their PSDs.

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/sysid/frf.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"

#include <string>
#include <vector>

namespace rigdrive::campaign {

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

}  // namespace rigdrive::campaign
