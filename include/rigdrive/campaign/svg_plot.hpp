#pragma once
// Small, dependency-free SVG line plots for campaign reports: a browser shows them, and
// rsvg-convert or Chromium turn them into PNG. One plot is one <svg> element.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rigdrive::campaign {

struct PlotSeries {
  std::string label;
  Eigen::VectorXd x, y;
  std::string color;  // CSS colour; empty picks from a palette
  bool markers = false;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width = 640, height = 300;
  bool log_y = false;
};

std::string svg_line_plot(const std::vector<PlotSeries>& series, const PlotOptions& options);

}  // namespace rigdrive::campaign
