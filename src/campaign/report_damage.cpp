#include "report_damage.hpp"

#include "rigdrive/campaign/svg_plot.hpp"
#include "rigdrive/signal/crossings.hpp"
#include "rigdrive/signal/rainflow.hpp"

#include <algorithm>
#include <string>

#include <cstdio>
#include <sstream>

namespace rigdrive::campaign {

std::string damage_report_sections(const ReportInput& in) {
  const signal::TimeHistory& a = in.desired;
  std::ostringstream html;
  double b = 0.0;
  for (const auto& run : in.runs) {
    if (!run.result->steps.empty()) b = run.result->steps.front().damage_exponent;
  }
  char t[64];
  std::snprintf(t, sizeof t, "%g", b);
  html << "<h2>Pseudo-damage ratio per iteration (b = " << t << ")</h2>\n"
       << "<p>D<sub>achieved</sub> / D<sub>desired</sub> per channel, D = &sum; n S<sup>b</sup> over the rainflow cycles "
          "(ASTM E1049-85): 1 is the desired damage.</p>\n<table><tr><th>strategy</th><th>iteration</th>";
  for (Eigen::Index c = 0; c < a.channels(); ++c) html << "<th>" << a.info(c).name << "</th>";
  html << "</tr>\n";
  for (const auto& run : in.runs) {
    for (const auto& s : run.result->steps) {
      html << "<tr><td style=\"text-align:left\">" << run.name << "</td><td>" << s.iteration << (s.accepted ? "" : "*") << "</td>";
      for (Eigen::Index c = 0; c < s.damage_ratio.size(); ++c) {
        std::snprintf(t, sizeof t, "%.4f", s.damage_ratio[c]);
        html << "<td>" << t << "</td>";
      }
      html << "</tr>\n";
    }
  }
  html << "</table>\n";

  // Level crossings: up-crossings of 41 levels across each desired channel's range.
  html << "<h2>Level crossings, desired vs achieved (best drive)</h2><div class=\"row\">";
  for (Eigen::Index c = 0; c < a.channels(); ++c) {
    const Eigen::VectorXd levels = signal::crossing_levels(a.channel(c).minCoeff(), a.channel(c).maxCoeff(), 41);
    std::vector<PlotSeries> series{{"desired", signal::level_crossings(a.channel(c), levels), levels, "#000", false}};
    for (const auto& run : in.runs) {
      series.push_back({run.name, signal::level_crossings(run.result->best_step().response.channel(c), levels), levels, "", false});
    }
    html << svg_line_plot(series, {.title = a.info(c).name + ": up-crossings per level", .x_label = "crossings",
                                   .y_label = "level [" + a.info(c).unit + "]", .width = 440, .height = 300});
  }
  html << "</div>\n";

  // Range histograms: rainflow cycles in 20 bins up to the largest range any record holds.
  html << "<h2>Rainflow range histograms, desired vs achieved (best drive)</h2><div class=\"row\">";
  for (Eigen::Index c = 0; c < a.channels(); ++c) {
    std::vector<std::pair<std::string, std::vector<signal::RainflowCycle>>> counted{{"desired", signal::rainflow(a.channel(c))}};
    for (const auto& run : in.runs) counted.emplace_back(run.name, signal::rainflow(run.result->best_step().response.channel(c)));
    double top = 0.0;
    for (const auto& [name, cycles] : counted) {
      for (const auto& cy : cycles) top = std::max(top, cy.range);
    }
    if (!(top > 0.0)) continue;
    const Eigen::VectorXd edges = Eigen::VectorXd::LinSpaced(21, 0.0, top);
    const Eigen::VectorXd centres = 0.5 * (edges.head(20) + edges.tail(20));
    std::vector<PlotSeries> series;
    for (const auto& [name, cycles] : counted) {
      // An empty bin is drawn at 0.1 cycles, below any real count (the least is half a cycle):
      // a log axis has no place for 0.
      const Eigen::VectorXd n = signal::range_histogram(cycles, edges).counts.cwiseMax(0.1);
      series.push_back({name, centres, n, name == "desired" ? "#000" : "", true});
    }
    html << svg_line_plot(series, {.title = a.info(c).name + ": cycles per range bin", .x_label = "range [" + a.info(c).unit + "]",
                                   .y_label = "cycles", .width = 440, .height = 300, .log_y = true});
  }
  html << "</div>\n";

  // The noise run's multiple coherence per response: where it is low, the inverse is poor.
  if (in.coherence && in.coherence->frequency_hz.size() > 1) {
    const sysid::FrfEstimate& coh = *in.coherence;
    std::vector<PlotSeries> series;
    for (Eigen::Index j = 0; j < coh.coherence.cols(); ++j) {
      const std::string name = j < a.channels() ? a.info(j).name : "response " + std::to_string(j + 1);
      series.push_back({name, coh.frequency_hz.tail(coh.frequency_hz.size() - 1), coh.coherence.col(j).tail(coh.frequency_hz.size() - 1), "", false});
    }
    html << "<h2>Coherence of the noise run</h2><div class=\"row\">"
         << svg_line_plot(series, {.title = "multiple coherence of each response with the drives (Welch, " +
                                                std::to_string(coh.segments) + " segments)",
                                   .x_label = "frequency [Hz]", .y_label = "coherence", .width = 660, .height = 300})
         << "</div>\n";
  }
  return html.str();
}

}  // namespace rigdrive::campaign
