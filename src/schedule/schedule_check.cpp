#include "rigdrive/schedule/schedule_check.hpp"

#include "rigdrive/schedule/block_rows.hpp"

#include <cmath>
#include <set>
#include <sstream>

namespace rigdrive::schedule {

namespace {

std::string entry_text(const Block& b) {
  std::ostringstream out;
  out << b.label << " (" << b.drive_text << " at level " << b.level << ")";
  return out.str();
}

// The first and last two rows of a block at its level: all a seam needs.
struct Ends {
  std::vector<double> head, tail;  // rows 0, 1 and n-2, n-1 (a one-sample drive repeats its row)
  long long samples = 0;
};

Ends ends_of(const signal::TimeHistory& d, const std::vector<Eigen::Index>& columns) {
  Ends e;
  e.samples = d.samples();
  const auto take = [&](long long k, std::vector<double>& out) {
    const long long c = std::max(0LL, std::min(k, e.samples - 1));
    for (const Eigen::Index col : columns) out.push_back(d(c, col));
  };
  take(0, e.head);
  take(1, e.head);
  take(e.samples - 2, e.tail);
  take(e.samples - 1, e.tail);
  return e;
}

// The seam from `a` into `b` through `join` taper rows: a's last two samples, the taper, b's
// first two. Velocity between neighbours, acceleration at every inner row.
std::optional<ScheduleRefusal> check_seam(const Block& from, const Ends& a, const Block& to, const Ends& b, long long join,
                                          const rig::RigConfig& rig) {
  const int n = static_cast<int>(rig.actuators.size());
  std::vector<std::vector<double>> rows;
  rows.emplace_back(a.tail.begin(), a.tail.begin() + n);
  rows.emplace_back(a.tail.begin() + n, a.tail.end());
  for (long long k = 1; k <= join; ++k) {
    std::vector<double> r(static_cast<std::size_t>(n));
    join_row(a.tail.data() + n, b.head.data(), n, k, join, r.data());
    rows.push_back(std::move(r));
  }
  rows.emplace_back(b.head.begin(), b.head.begin() + n);
  rows.emplace_back(b.head.begin() + n, b.head.end());
  // Row i names: 0, 1 are a's last samples, then join samples 1..join, then b's samples 0, 1.
  const auto name = [&](std::size_t i, long long& sample) -> std::string {
    const auto last = static_cast<std::size_t>(join) + 2;
    if (i < 2) {
      sample = a.samples - 2 + static_cast<long long>(i);
      return "the end of " + entry_text(from);
    }
    if (i < last) {
      sample = static_cast<long long>(i) - 1;
      return "join sample " + std::to_string(sample) + " of " + std::to_string(join);
    }
    sample = static_cast<long long>(i - last);
    return "the start of " + entry_text(to);
  };
  const double fs = rig.sample_rate_hz;
  const std::string seam_base = from.label == to.label ? "back to back repeats of " + entry_text(to)
                                                       : (join > 0 ? "the join" : "the step (join_s = 0)") +
                                                             std::string(" from ") + from.label + " into " + to.label;
  for (int c = 0; c < n; ++c) {
    const rig::ActuatorConfig& act = rig.actuators[static_cast<std::size_t>(c)];
    // Velocities first, then accelerations, as the drive check does: a step shows as the
    // velocity into the sample after it.
    for (std::size_t i = 1; i < rows.size(); ++i) {
      const double v = (rows[i][c] - rows[i - 1][c]) * fs;
      if (std::fabs(v) > act.max_velocity_m_s) {
        long long s = 0;
        const std::string at = name(i, s);
        return ScheduleRefusal{entry_text(to), seam_base + ", at " + at, {act.name, s, "max_velocity_m_s", v, act.max_velocity_m_s}};
      }
    }
    for (std::size_t i = 1; i + 1 < rows.size(); ++i) {
      const double acc = (rows[i + 1][c] - 2.0 * rows[i][c] + rows[i - 1][c]) * fs * fs;
      if (std::fabs(acc) > act.max_acceleration_m_s2) {
        long long s = 0;
        const std::string at = name(i, s);
        return ScheduleRefusal{entry_text(to), seam_base + ", at " + at,
                               {act.name, s, "max_acceleration_m_s2", acc, act.max_acceleration_m_s2}};
      }
    }
  }
  return std::nullopt;
}

}  // namespace

std::string ScheduleRefusal::message() const {
  std::string m = "schedule refused: " + entry + ": ";
  if (!seam.empty()) m += seam + ": ";
  return m + refusal.message();
}

std::optional<ScheduleRefusal> check_plan(const Plan& plan, const rig::RigConfig& rig, const std::string& rows_dir) {
  std::vector<Ends> ends;
  for (const Block& b : plan.blocks) {
    const signal::TimeHistory scaled = scale_drive(read_block_drive(b), b, rig);
    std::optional<rig::DriveRefusal> r;
    try {
      r = rig::check_drive(scaled, rig);
    } catch (const std::exception& e) {
      throw ScheduleError(entry_text(b) + ": " + e.what());
    }
    if (r) return ScheduleRefusal{entry_text(b), "", *r};
    const std::vector<Eigen::Index> columns = rig::map_drive_channels(scaled, rig);
    ends.push_back(ends_of(scaled, columns));
    if (!rows_dir.empty()) {
      try {
        write_block_rows(block_rows_path(rows_dir, static_cast<int>(ends.size() - 1)), scaled, columns);
      } catch (const std::exception& e) {
        throw ScheduleError(entry_text(b) + ": cannot keep the checked drive: " + e.what());
      }
    }
  }
  std::set<std::pair<int, int>> seen;
  for (std::size_t i = 1; i < plan.plays.size(); ++i) {
    const int from = plan.plays[i - 1].block;
    const int to = plan.plays[i].block;
    if (!seen.insert({from, to}).second) continue;
    const auto fb = static_cast<std::size_t>(from);
    const auto tb = static_cast<std::size_t>(to);
    if (auto r = check_seam(plan.blocks[fb], ends[fb], plan.blocks[tb], ends[tb], plan.join_samples(i), rig)) return r;
  }
  return std::nullopt;
}

}  // namespace rigdrive::schedule
