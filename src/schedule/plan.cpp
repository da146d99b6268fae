#include "rigdrive/schedule/plan.hpp"

#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/io/file_error.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <cmath>
#include <iomanip>
#include <map>
#include <numbers>
#include <sstream>

namespace rigdrive::schedule {

namespace {

std::string number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

std::string where(const Block& b) { return b.label + " (" + b.drive_text + " at level " + number(b.level) + ")"; }

// One block per drive entry, in file order.
void collect(const std::vector<Entry>& entries, double level, Plan& plan, std::map<const Entry*, int>& ids) {
  for (const Entry& e : entries) {
    if (e.is_loop()) {
      collect(e.entries, level * e.level, plan, ids);
      continue;
    }
    ids[&e] = static_cast<int>(plan.blocks.size());
    plan.blocks.push_back(Block{e.label, e.drive, e.drive_text, level * e.level, e.join_s, 0, 0.0});
  }
}

void walk(const std::vector<Entry>& entries, long long cycle, const std::map<const Entry*, int>& ids, Plan& plan,
          std::vector<long long>& passes) {
  for (const Entry& e : entries) {
    for (long long k = 0; k < e.repeats; ++k) {
      if (e.is_loop()) {
        walk(e.entries, cycle, ids, plan, passes);
        continue;
      }
      if (plan.plays.size() >= max_plays) {
        throw ScheduleError(plan.schedule_path + ": the schedule unrolls to more than " + std::to_string(max_plays) +
                            " plays; use fewer, longer drives");
      }
      const int b = ids.at(&e);
      plan.plays.push_back(Play{b, passes[static_cast<std::size_t>(b)]++, k, cycle});
    }
  }
}

}  // namespace

long long Plan::join_samples(std::size_t i) const {
  if (i == 0 || i >= plays.size()) return 0;
  const int from = plays[i - 1].block;
  const int to = plays[i].block;
  if (from == to) return 0;
  const Block& b = blocks[static_cast<std::size_t>(to)];
  return std::llround(b.join_s * b.sample_rate_hz);
}

Plan make_plan(const Schedule& s) {
  Plan plan;
  plan.schedule_path = s.path;
  plan.drift_warning = s.drift_warning;
  plan.drift_stop = s.drift_stop;
  plan.record_every = s.record_every;
  plan.record_budget_mb = s.record_budget_mb;
  std::map<const Entry*, int> ids;
  collect(s.entries, 1.0, plan, ids);
  std::vector<long long> passes(plan.blocks.size(), 0);
  for (long long c = 0; c < s.repeats; ++c) walk(s.entries, c, ids, plan, passes);
  return plan;
}

signal::TimeHistory read_block_drive(const Block& b) {
  try {
    return io::read_rpc3(b.drive).history;
  } catch (const std::exception& e) {
    throw ScheduleError(b.label + ": cannot read the drive: " + e.what());
  }
}

void measure_blocks(Plan& plan) {
  const Block* first = nullptr;
  for (Block& b : plan.blocks) {
    const signal::TimeHistory d = read_block_drive(b);
    if (d.samples() < 1) throw ScheduleError(b.label + ": the drive " + b.drive + " has no samples");
    b.samples = d.samples();
    b.sample_rate_hz = d.sample_rate();
    if (first != nullptr && !signal::same_rate(d, first->sample_rate_hz)) {
      throw ScheduleError(b.label + ": the drive " + b.drive + " runs at " + number(b.sample_rate_hz) + " Hz, " +
                          first->label + "'s at " + number(first->sample_rate_hz) + " Hz");
    }
    if (first == nullptr) first = &b;
  }
}

double plan_seconds(const Plan& plan, const rig::RigConfig* rig) {
  double samples = 0.0;
  for (std::size_t i = 0; i < plan.plays.size(); ++i) {
    samples += static_cast<double>(plan.blocks[static_cast<std::size_t>(plan.plays[i].block)].samples + plan.join_samples(i));
  }
  const double fs = plan.blocks.empty() ? 1.0 : plan.blocks.front().sample_rate_hz;
  double s = fs > 0.0 ? samples / fs : 0.0;
  if (rig != nullptr) s += rig->ramp_in_s + rig->ramp_out_s;
  return s;
}

namespace {
std::string clock_text(double seconds) {
  const auto total = static_cast<long long>(std::llround(seconds));
  std::ostringstream out;
  out << total / 3600 << ":" << std::setw(2) << std::setfill('0') << (total / 60) % 60 << ":" << std::setw(2)
      << std::setfill('0') << total % 60;
  return out.str();
}
}  // namespace

std::string describe(const Plan& plan, const Schedule& s, const rig::RigConfig* rig) {
  std::ostringstream out;
  out.precision(6);
  out << "schedule " << plan.schedule_path << ": " << s.repeats << (s.repeats == 1 ? " pass" : " passes")
      << " of the cycle\n";
  std::vector<long long> plays(plan.blocks.size(), 0);
  for (const Play& p : plan.plays) ++plays[static_cast<std::size_t>(p.block)];
  for (std::size_t b = 0; b < plan.blocks.size(); ++b) {
    const Block& k = plan.blocks[b];
    const double one = k.sample_rate_hz > 0 ? static_cast<double>(k.samples) / k.sample_rate_hz : 0.0;
    out << "  " << k.label << "  " << k.drive_text << "  level " << k.level << "  join " << k.join_s << " s  "
        << one << " s per play, " << plays[b] << " plays, " << clock_text(one * static_cast<double>(plays[b])) << "\n";
  }
  double join_s = 0.0;
  for (std::size_t i = 0; i < plan.plays.size(); ++i) {
    const Block& k = plan.blocks[static_cast<std::size_t>(plan.plays[i].block)];
    if (k.sample_rate_hz > 0) join_s += static_cast<double>(plan.join_samples(i)) / k.sample_rate_hz;
  }
  out << "  joins " << join_s << " s";
  if (rig != nullptr) out << ", ramps " << rig->ramp_in_s + rig->ramp_out_s << " s";
  const double total = plan_seconds(plan, rig);
  out << "\n" << plan.plays.size() << " plays, total " << clock_text(total) << " (" << total << " s)";
  if (rig == nullptr) out << " without the ramps (give the rig's configuration for them)";
  out << "\n";
  if (s.drift_warning > 0.0 || s.drift_stop > 0.0) {
    out << "drift against each entry's first play: warning at " << s.drift_warning << ", stop at " << s.drift_stop << "\n";
  }
  return out.str();
}

signal::TimeHistory scale_drive(signal::TimeHistory drive, const Block& b, const rig::RigConfig& rig) {
  std::vector<Eigen::Index> columns;
  try {
    columns = rig::map_drive_channels(drive, rig);
  } catch (const std::exception& e) {
    throw ScheduleError(where(b) + ": " + e.what());
  }
  for (std::size_t a = 0; a < rig.actuators.size(); ++a) {
    const double hold = rig.actuators[a].hold_position_m;
    auto x = drive.channel(columns[a]);
    x.array() = (x.array() - hold) * b.level + hold;
  }
  return drive;
}

void join_row(const double* from, const double* to, int actuators, long long k, long long samples, double* out) {
  const double w = 0.5 * (1.0 - std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(samples + 1)));
  for (int a = 0; a < actuators; ++a) out[a] = from[a] + (to[a] - from[a]) * w;
}

}  // namespace rigdrive::schedule
