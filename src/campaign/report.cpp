#include "rigdrive/campaign/report.hpp"

#include "report_damage.hpp"

#include "rigdrive/campaign/svg_plot.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/signal/psd.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace rigdrive::campaign {

namespace {

Eigen::VectorXd time_axis(Eigen::Index first, Eigen::Index n, double fs) {
  return Eigen::VectorXd::LinSpaced(n, static_cast<double>(first) / fs, static_cast<double>(first + n - 1) / fs);
}

}  // namespace

void write_report(const std::string& path, const ReportInput& in) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>rigdrive campaign report</title>\n"
          "<style>body{font-family:sans-serif;margin:20px;max-width:1340px} h2{margin-top:28px} "
          "table{border-collapse:collapse} td,th{border:1px solid #ccc;padding:3px 8px;text-align:right} "
          ".row{display:flex;flex-wrap:wrap;gap:8px}</style></head><body>\n"
          "<h1>rigdrive campaign report</h1>\n";
  const signal::TimeHistory& a = in.desired;
  const double fs = a.sample_rate();

  // Summary table.
  html << "<h2>Result</h2><table><tr><th>strategy</th><th>best iteration</th><th>best max m<sub>i</sub></th>";
  for (Eigen::Index c = 0; c < a.channels(); ++c) html << "<th>m<sub>" << a.info(c).name << "</sub></th>";
  html << "<th>stopped because</th></tr>\n";
  for (const auto& run : in.runs) {
    if (run.result->steps.empty()) {
      html << "<tr><td style=\"text-align:left\">" << run.name << "</td><td colspan=\"" << a.channels() + 2
           << "\">no drive played</td><td style=\"text-align:left\">" << run.result->stop_reason << "</td></tr>\n";
      continue;
    }
    const auto& best = run.result->best_step();
    char b[64];
    html << "<tr><td style=\"text-align:left\">" << run.name << "</td><td>" << best.iteration << "</td>";
    std::snprintf(b, sizeof b, "%.4f", best.max_error_ratio());
    html << "<td>" << b << "</td>";
    for (Eigen::Index c = 0; c < best.error_ratio.size(); ++c) {
      std::snprintf(b, sizeof b, "%.4f", best.error_ratio[c]);
      html << "<td>" << b << "</td>";
    }
    html << "<td style=\"text-align:left\">" << run.result->stop_reason << "</td></tr>\n";
  }
  html << "</table>\n";

  // The plots show the strategies that played a drive.
  ReportInput played{.desired = in.desired, .linear_model = in.linear_model, .frf_model = in.frf_model, .runs = {},
                     .coherence = in.coherence};
  for (const auto& run : in.runs) {
    if (!run.result->steps.empty()) played.runs.push_back(run);
  }

  // m_i per iteration.
  std::vector<PlotSeries> conv;
  for (const auto& run : played.runs) {
    PlotSeries s{run.name, {}, {}, "", true};
    s.x.resize(static_cast<Eigen::Index>(run.result->steps.size()));
    s.y.resize(s.x.size());
    for (std::size_t i = 0; i < run.result->steps.size(); ++i) {
      s.x[static_cast<Eigen::Index>(i)] = run.result->steps[i].iteration;
      s.y[static_cast<Eigen::Index>(i)] = run.result->steps[i].max_error_ratio();
    }
    conv.push_back(std::move(s));
  }
  html << "<h2>Convergence</h2><div class=\"row\">"
       << svg_line_plot(conv, {.title = "max m_i per iteration", .x_label = "iteration", .y_label = "max_i RMS(a - a~)/RMS(a)",
                               .width = 640, .height = 320, .log_y = true})
       << "</div>\n";

  html << damage_report_sections(played);

  // Impulse responses of the inverse models.
  html << "<h2>Inverse impulse responses H<sup>inv</sup>(k)</h2><div class=\"row\">";
  for (Eigen::Index d = 0; d < in.linear_model.drives(); ++d) {
    for (Eigen::Index r = 0; r < in.linear_model.responses(); ++r) {
      PlotSeries td{"time-domain LS", Eigen::VectorXd::LinSpaced(in.linear_model.taps(), in.linear_model.kmin(), in.linear_model.kmax()),
                    in.linear_model.impulse_response(d, r), "", false};
      PlotSeries frf{"FRF baseline", Eigen::VectorXd::LinSpaced(in.frf_model.taps(), in.frf_model.kmin(), in.frf_model.kmax()),
                     in.frf_model.impulse_response(d, r), "#999", false};
      html << svg_line_plot({frf, td}, {.title = "drive " + std::to_string(d + 1) + " from response " + std::to_string(r + 1),
                                        .x_label = "lag k [samples]", .y_label = "m per m/s^2", .width = 440, .height = 260});
    }
  }
  html << "</div>\n";

  // Desired vs achieved: 4 s around the largest desired peak, and the PSDs.
  Eigen::Index peak_row = 0, peak_col = 0;
  a.data().cwiseAbs().maxCoeff(&peak_row, &peak_col);
  const auto window = std::min<Eigen::Index>(a.samples(), static_cast<Eigen::Index>(4.0 * fs));
  const Eigen::Index first = std::clamp<Eigen::Index>(peak_row - window / 2, 0, a.samples() - window);
  const signal::WelchOptions welch{.segment_length = 1024, .overlap = 0.5};
  const signal::Spectrum desired_psd = signal::welch_psd(a, welch);
  for (Eigen::Index c = 0; c < a.channels(); ++c) {
    html << "<h2>" << a.info(c).name << ": desired vs achieved</h2><div class=\"row\">";
    std::vector<PlotSeries> ts{{"desired", time_axis(first, window, fs), a.channel(c).segment(first, window), "#000", false}};
    std::vector<PlotSeries> psd{{"desired", desired_psd.frequency_hz, desired_psd.psd.col(c), "#000", false}};
    for (const auto& run : played.runs) {
      const auto& best = run.result->best_step();
      ts.push_back({run.name, time_axis(first, window, fs), best.response.channel(c).segment(first, window), "", false});
      const signal::Spectrum sp = signal::welch_psd(best.response, welch);
      psd.push_back({run.name, sp.frequency_hz, sp.psd.col(c), "", false});
    }
    html << svg_line_plot(ts, {.title = "time history around the largest peak", .x_label = "time [s]",
                               .y_label = a.info(c).unit, .width = 660, .height = 300})
         << svg_line_plot(psd, {.title = "PSD (Welch, 1024)", .x_label = "frequency [Hz]", .y_label = a.info(c).unit + "^2/Hz",
                                .width = 660, .height = 300, .log_y = true})
         << "</div>\n";
  }
  html << "</body></html>\n";
  const std::string text = html.str();
  io::write_file_atomically(path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

std::string iteration_table(const std::vector<ReportRun>& runs, double tau, int max_iterations) {
  const auto format = [](const char* fmt, auto... args) {
    char b[512];
    std::snprintf(b, sizeof b, fmt, args...);
    return std::string(b);
  };
  int width = 18;
  for (const auto& r : runs) width = std::max(width, static_cast<int>(r.name.size()));
  std::string table = format("\nmax m_i per iteration (tau = %g; '*': the drive was rejected, its error grew)\n%5s", tau, "iter");
  for (const auto& r : runs) table += format(" %*s", width, r.name.c_str());
  table += "\n";
  for (int i = 0; i <= max_iterations; ++i) {
    bool any = false;
    std::string row = format("%5d", i);
    for (const auto& r : runs) {
      if (static_cast<std::size_t>(i) < r.result->steps.size()) {
        const auto& st = r.result->steps[static_cast<std::size_t>(i)];
        row += format(" %*.4f%s", width - 1, st.max_error_ratio(), st.accepted ? " " : "*");
        any = true;
      } else {
        row += format(" %*s", width, "");
      }
    }
    if (any) table += row + "\n";
  }
  table += "\n";
  for (const auto& r : runs) {
    if (r.result->steps.empty()) {
      table += format("%-*s no drive played; %s\n", width, r.name.c_str(), r.result->stop_reason.c_str());
      continue;
    }
    table += format("%-*s best max m_i %.4f at iteration %d; %s\n", width, r.name.c_str(), r.result->best_step().max_error_ratio(),
                    r.result->best_step().iteration, r.result->stop_reason.c_str());
  }
  return table;
}

IterationCsv::IterationCsv(const std::string& path, const signal::TimeHistory& desired) : out_(path) {
  if (!out_) throw std::runtime_error(path + ": cannot write the iterations file");
  out_ << "strategy,iteration,accepted,step,short_plays,short_play_s";
  for (Eigen::Index c = 0; c < desired.channels(); ++c) out_ << ",m_" << desired.info(c).name;
  for (Eigen::Index c = 0; c < desired.channels(); ++c) out_ << ",damage_" << desired.info(c).name;
  out_ << "\n";
}

void IterationCsv::add(const std::string& strategy_key, const control::IterationStep& s) {
  out_ << strategy_key << "," << s.iteration << "," << (s.accepted ? 1 : 0) << "," << s.step << "," << s.short_plays.plays << ","
       << s.short_plays.seconds;
  for (Eigen::Index c = 0; c < s.error_ratio.size(); ++c) out_ << "," << s.error_ratio[c];
  for (Eigen::Index c = 0; c < s.damage_ratio.size(); ++c) out_ << "," << s.damage_ratio[c];
  out_ << "\n" << std::flush;
}

}  // namespace rigdrive::campaign
