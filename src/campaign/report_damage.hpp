#pragma once
// The report's durability sections: the pseudo-damage ratio per channel per iteration of each
// strategy, and the level-crossing spectra and rainflow range histograms of the desired response
// beside each strategy's best, and the noise run's coherence.

#include "rigdrive/campaign/report.hpp"

#include <string>

namespace rigdrive::campaign {

std::string damage_report_sections(const ReportInput& input);

}  // namespace rigdrive::campaign
