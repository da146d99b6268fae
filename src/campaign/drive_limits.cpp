#include "drive_limits.hpp"

#include "rigdrive/campaign/noise_sizing.hpp"
#include "rigdrive/campaign/play_journal.hpp"
#include "rigdrive/control/iteration.hpp"
#include "rigdrive/rig/rig_config_file.hpp"
#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/limits/clip.hpp"
#include "rigdrive/limits/constrain.hpp"

namespace rigdrive::campaign {

namespace {

// A line per actuator as one progress line: "LEFT_Z: ...; RIGHT_Z: ...".
std::string one_line(std::string text) {
  while (!text.empty() && text.back() == '\n') text.pop_back();
  for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at)) text.replace(at, 1, "; ");
  return text;
}

}  // namespace

DriveLimits::DriveLimits(const LimitsStep& step, control::Rig& rig, const CampaignHooks& hooks)
    : policy_(step.policy), check_(hooks.check_drive) {
  if (!step.rig_config.empty()) rig_ = rig::load_rig_config(step.rig_config.string());
  if (!rig_) rig_ = daemon_limits(rig);
}

std::optional<std::string> DriveLimits::refusal(const signal::TimeHistory& drive) const {
  if (rig_) {
    if (auto r = rig::check_drive(drive, *rig_)) return r->message();
  }
  if (check_) return check_(drive);
  return std::nullopt;
}

std::function<signal::TimeHistory(const signal::TimeHistory&)> DriveLimits::policy(
    const std::vector<signal::ChannelInfo>& channels, const limits::ForwardModel* forward, const limits::DriveSolveOptions& solve,
    Progress& p) const {
  if (!rig_ || policy_ == LimitPolicy::refuse) return {};
  const std::vector<limits::ActuatorLimits> exact = limits::limits_for_drive(channels, *rig_);
  if (policy_ == LimitPolicy::clip) {
    // Drives play as float32 (RPC III to the daemon, and the journal): clip a hair inside the
    // limits so that the rounding cannot put a sample that sits at a limit over it.
    std::vector<limits::ActuatorLimits> inside = exact;
    for (auto& a : inside) {
      const double shrink = 1.0 - 1e-6;
      a.stroke_min_m = a.hold_position_m + (a.stroke_min_m - a.hold_position_m) * shrink;
      a.stroke_max_m = a.hold_position_m + (a.stroke_max_m - a.hold_position_m) * shrink;
      a.max_velocity_m_s *= shrink;
      a.max_acceleration_m_s2 *= shrink;
    }
    return [exact, inside, &p](const signal::TimeHistory& d) {
      if (limits::within_limits(rounded_to_float(d), exact)) return d;
      signal::TimeHistory clipped = rounded_to_float(limits::clip_drive(d, inside));
      p.say("        the drive exceeds the actuators' limits: clipped (limits.policy = \"clip\")");
      return clipped;
    };
  }
  if (!forward) throw std::logic_error("limits.policy = \"optimize\" without the forward model");
  return [exact, forward, solve, &p](const signal::TimeHistory& d) {
    if (limits::within_limits(rounded_to_float(d), exact)) return d;
    try {
      // The drive within the limits whose predicted response is nearest the computed drive's.
      limits::ConstrainOptions co;
      co.solve = solve;
      const limits::ConstrainedDrive c = limits::constrain_drive(*forward, forward->apply(d), exact, co);
      p.say("        the drive exceeds the actuators' limits: replaced by the nearest drive within them (Ipopt, " +
            std::to_string(c.iterations) + " iterations); " + one_line(limits::describe(c.use)));
      return rounded_to_float(c.drive);
    } catch (const limits::LimitsError& e) {
      throw control::DriveRefused(std::string("no drive within the actuators' limits was found: ") + e.what());
    } catch (const limits::DriveSolveError& e) {
      throw control::DriveRefused(std::string("the drive could not be solved within the actuators' limits: ") + e.what());
    }
  };
}

std::string DriveLimits::describe() const {
  if (!rig_) return "the actuators' limits unknown: drives play as computed";
  switch (policy_) {
    case LimitPolicy::optimize:
      return "a drive beyond the actuators' limits is solved within them (limits.policy = \"optimize\")";
    case LimitPolicy::clip:
      return "a drive beyond the actuators' limits is clipped (limits.policy = \"clip\")";
    case LimitPolicy::refuse:
      break;
  }
  return "a drive beyond the actuators' limits is not played (limits.policy = \"refuse\")";
}

}  // namespace rigdrive::campaign
