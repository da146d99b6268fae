#include "rigdrive/campaign/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace rigdrive::campaign {

namespace {

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// "Nice" tick step for a range: 1, 2 or 5 times a power of ten.
double tick_step(double span, int target_ticks) {
  const double raw = span / target_ticks;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * mag) return m * mag;
  }
  return 10.0 * mag;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return b;
}

}  // namespace

std::string svg_line_plot(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  const double left = 70, right = 20, top = 30, bottom = 45;
  const double pw = o.width - left - right, ph = o.height - top - bottom;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto ty = [&](double y) { return o.log_y ? std::log10(std::max(y, 1e-300)) : y; };
  for (const auto& s : series) {
    for (Eigen::Index i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (o.log_y && s.y[i] <= 0)) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, ty(s.y[i]));
      y1 = std::max(y1, ty(s.y[i]));
    }
  }
  if (!std::isfinite(x0)) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) { y1 += 0.5; y0 -= 0.5; }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return top + (1.0 - (ty(y) - y0) / (y1 - y0)) * ph; };

  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << o.width << "\" height=\"" << o.height
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"" << o.width / 2 << "\" y=\"18\" text-anchor=\"middle\" font-size=\"13\" font-weight=\"bold\">" << escape(o.title) << "</text>\n";
  // Grid and ticks.
  const double xs = tick_step(x1 - x0, 8);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
    svg << "<line x1=\"" << px(x) << "\" y1=\"" << top << "\" x2=\"" << px(x) << "\" y2=\"" << top + ph << "\" stroke=\"#ddd\"/>"
        << "<text x=\"" << px(x) << "\" y=\"" << top + ph + 14 << "\" text-anchor=\"middle\">" << fmt(x) << "</text>\n";
  }
  std::vector<double> y_ticks;  // in plotted units (log10 of the value on a log axis)
  if (o.log_y) {
    // 1, 2 and 5 per decade while few decades are shown, decades alone otherwise.
    const bool fine = (y1 - y0) < 3.0;
    for (double d = std::floor(y0); d <= std::ceil(y1); d += 1.0) {
      for (double m : {1.0, 2.0, 5.0}) {
        if (m != 1.0 && !fine) continue;
        const double t = d + std::log10(m);
        if (t >= y0 && t <= y1) y_ticks.push_back(t);
      }
    }
  } else {
    const double ys = tick_step(y1 - y0, 6);
    for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9 * ys; y += ys) y_ticks.push_back(y);
  }
  for (double y : y_ticks) {
    const double yy = top + (1.0 - (y - y0) / (y1 - y0)) * ph;
    svg << "<line x1=\"" << left << "\" y1=\"" << yy << "\" x2=\"" << left + pw << "\" y2=\"" << yy << "\" stroke=\"#ddd\"/>"
        << "<text x=\"" << left - 5 << "\" y=\"" << yy + 4 << "\" text-anchor=\"end\">" << fmt(o.log_y ? std::pow(10.0, y) : y) << "</text>\n";
  }
  svg << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph << "\" fill=\"none\" stroke=\"#444\"/>\n";
  svg << "<text x=\"" << left + pw / 2 << "\" y=\"" << o.height - 8 << "\" text-anchor=\"middle\">" << escape(o.x_label) << "</text>\n";
  svg << "<text transform=\"translate(14," << top + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">" << escape(o.y_label) << "</text>\n";
  // Series, thinned to about two points per pixel column.
  for (std::size_t s = 0; s < series.size(); ++s) {
    const auto& ser = series[s];
    const std::string color = ser.color.empty() ? kPalette[s % 6] : ser.color;
    const Eigen::Index n = ser.x.size();
    const Eigen::Index step = std::max<Eigen::Index>(1, n / static_cast<Eigen::Index>(2 * pw));
    svg << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"1.2\" points=\"";
    for (Eigen::Index i = 0; i < n; i += step) {
      if (!std::isfinite(ser.y[i]) || (o.log_y && ser.y[i] <= 0)) continue;
      svg << px(ser.x[i]) << "," << py(ser.y[i]) << " ";
    }
    svg << "\"/>\n";
    if (ser.markers) {
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!std::isfinite(ser.y[i]) || (o.log_y && ser.y[i] <= 0)) continue;
        svg << "<circle cx=\"" << px(ser.x[i]) << "\" cy=\"" << py(ser.y[i]) << "\" r=\"3\" fill=\"" << color << "\"/>";
      }
      svg << "\n";
    }
  }
  // Legend, on a white box drawn after the lines so none runs through it.
  for (std::size_t s = 0; s < series.size(); ++s) {
    const std::string color = series[s].color.empty() ? kPalette[s % 6] : series[s].color;
    const double ly = top + 12 + 14.0 * static_cast<double>(s);
    if (s == 0) {
      svg << "<rect x=\"" << left + pw - 155 << "\" y=\"" << top + 3 << "\" width=\"150\" height=\""
          << 14.0 * static_cast<double>(series.size()) + 4 << "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#ccc\"/>\n";
    }
    svg << "<line x1=\"" << left + pw - 150 << "\" y1=\"" << ly << "\" x2=\"" << left + pw - 130 << "\" y2=\"" << ly
        << "\" stroke=\"" << color << "\" stroke-width=\"2\"/><text x=\"" << left + pw - 125 << "\" y=\"" << ly + 4 << "\">"
        << escape(series[s].label) << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace rigdrive::campaign
