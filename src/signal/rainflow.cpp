#include "rigdrive/signal/rainflow.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rigdrive::signal {

std::vector<double> turning_points(const Eigen::Ref<const Eigen::VectorXd>& x, double gate) {
  if (!(gate >= 0.0) || !std::isfinite(gate)) throw std::invalid_argument("rainflow: gate must be finite and >= 0");
  std::vector<double> out;
  const Eigen::Index n = x.size();
  for (Eigen::Index k = 0; k < n; ++k) {
    if (!std::isfinite(x[k])) throw std::invalid_argument("rainflow: non-finite value at sample " + std::to_string(k));
  }
  if (n == 0) return out;
  out.push_back(x[0]);
  // direction 0 until the signal has left the start by more than the gate; then `extreme` is the
  // peak (direction +1) or valley (-1) being followed, kept once the signal turns by more than
  // the gate. With gate 0 any strict turn counts, and a plateau holds the extreme once.
  int direction = 0;
  double extreme = x[0];
  for (Eigen::Index k = 1; k < n; ++k) {
    const double v = x[k];
    if (direction == 0) {
      if (v - x[0] > gate) {
        direction = 1;
        extreme = v;
      } else if (x[0] - v > gate) {
        direction = -1;
        extreme = v;
      }
    } else if (direction > 0) {
      if (v > extreme) {
        extreme = v;
      } else if (extreme - v > gate) {
        out.push_back(extreme);
        direction = -1;
        extreme = v;
      }
    } else {
      if (v < extreme) {
        extreme = v;
      } else if (v - extreme > gate) {
        out.push_back(extreme);
        direction = 1;
        extreme = v;
      }
    }
  }
  if (direction != 0) out.push_back(extreme);
  return out;
}

namespace {

void add(std::vector<RainflowCycle>& cycles, double a, double b, double count) {
  cycles.push_back({std::abs(a - b), 0.5 * (a + b), count});
}

// ASTM E1049-85 5.4.4, three-point method. The stack's bottom is the starting point S: a range
// Y that contains S counts half and S moves on (step 5), any other Y at least as small as the
// range X after it counts full and leaves (step 4); at the end every range left counts half (6).
std::vector<RainflowCycle> three_point(const std::vector<double>& points) {
  std::vector<RainflowCycle> cycles;
  std::vector<double> stack;
  for (const double p : points) {
    stack.push_back(p);
    while (stack.size() >= 3) {
      const std::size_t s = stack.size();
      const double x = std::abs(stack[s - 1] - stack[s - 2]);
      const double y = std::abs(stack[s - 2] - stack[s - 3]);
      if (x < y) break;
      if (s == 3) {
        add(cycles, stack[0], stack[1], 0.5);
        stack.erase(stack.begin());
      } else {
        add(cycles, stack[s - 3], stack[s - 2], 1.0);
        stack.erase(stack.end() - 3, stack.end() - 1);
      }
    }
  }
  for (std::size_t i = 0; i + 1 < stack.size(); ++i) add(cycles, stack[i], stack[i + 1], 0.5);
  return cycles;
}

// Drops points that are no reversal of their neighbours (equal, or in line), as joining the end
// of a history to its start can leave.
std::vector<double> reversals_only(const std::vector<double>& p) {
  std::vector<double> out;
  for (const double v : p) {
    if (!out.empty() && v == out.back()) continue;
    if (out.size() >= 2 && (out.back() - out[out.size() - 2]) * (v - out.back()) > 0.0) out.back() = v;
    else out.push_back(v);
  }
  return out;
}

}  // namespace

std::vector<RainflowCycle> rainflow_turning_points(const std::vector<double>& points, RainflowResidue residue) {
  if (points.size() < 2) return {};
  if (residue == RainflowResidue::HalfCycles) return three_point(points);
  // A repeated history, started and ended at its largest peak: the starting point is then never
  // inside a range that a later one exceeds, so the half cycles left pair into whole ones.
  const auto top = std::max_element(points.begin(), points.end()) - points.begin();
  std::vector<double> cyc(points.begin() + top, points.end());
  cyc.insert(cyc.end(), points.begin(), points.begin() + top + 1);
  std::vector<RainflowCycle> halves = three_point(reversals_only(cyc));
  // Step 5's half cycles out of the top and step 6's back into it come in equal pairs.
  std::vector<RainflowCycle> out;
  std::vector<RainflowCycle> open;
  for (const auto& c : halves) {
    if (c.count == 1.0) {
      out.push_back(c);
      continue;
    }
    auto match = std::find_if(open.begin(), open.end(), [&](const RainflowCycle& o) {
      return o.range == c.range && o.mean == c.mean;
    });
    if (match != open.end()) {
      out.push_back({c.range, c.mean, 1.0});
      open.erase(match);
    } else {
      open.push_back(c);
    }
  }
  out.insert(out.end(), open.begin(), open.end());  // none for a true reversal sequence
  return out;
}

std::vector<RainflowCycle> rainflow(const Eigen::Ref<const Eigen::VectorXd>& x, const RainflowOptions& options) {
  return rainflow_turning_points(turning_points(x, options.gate), options.residue);
}

double cycle_count(const std::vector<RainflowCycle>& cycles) {
  double n = 0.0;
  for (const auto& c : cycles) n += c.count;
  return n;
}

}  // namespace rigdrive::signal
