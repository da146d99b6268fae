#include "rigdrive/daemon/recorder.hpp"

namespace rigdrive::daemon {

Recorder::Recorder(const RigConfig& rig, long long drive_samples) : rig_(rig), drive_samples_(drive_samples) {
  // Ramps plus the drive plus slack: no reallocation while playing.
  ticks_.reserve(static_cast<std::size_t>(drive_samples + rig.ramp_ticks(rig.ramp_in_s) +
                                          2 * rig.ramp_ticks(rig.ramp_out_s) + 64));
}

bool Recorder::add(const TickRecord& r) {
  if (finished_) return false;
  const bool enabled = rules(r.state).nodes_enabled;
  if (!started_) {
    if (!enabled) return false;
    started_ = true;
  }
  if (!enabled) {
    finished_ = true;
    ended_in_fault_ = r.state == PlaybackState::fault;
    return true;
  }
  ticks_.push_back(r);
  return false;
}

Recording Recorder::result() const {
  Recording rec;
  const int n = static_cast<int>(rig_.actuators.size());
  const int m = static_cast<int>(rig_.responses.size());
  std::vector<signal::ChannelInfo> info;
  for (const auto& r : rig_.responses) info.push_back({r.name, r.unit});
  for (const auto& a : rig_.actuators) info.push_back({"CMD_" + a.name, "m"});
  for (const auto& a : rig_.actuators) info.push_back({"FB_" + a.name, "m"});
  const auto rows = static_cast<Eigen::Index>(ticks_.size());
  rec.full = signal::TimeHistory(info, rig_.sample_rate_hz, rows);
  std::vector<double> last(static_cast<std::size_t>(m + n), 0.0);
  for (int a = 0; a < n; ++a) last[static_cast<std::size_t>(m + a)] = rig_.actuators[static_cast<std::size_t>(a)].hold_position_m;
  long long played = 0;
  for (Eigen::Index t = 0; t < rows; ++t) {
    const TickRecord& r = ticks_[static_cast<std::size_t>(t)];
    if (t == 0) rec.first_tick = r.tick;
    if (!r.complete) ++rec.lost_ticks;
    for (int j = 0; j < m; ++j) {
      if (r.response_received & (std::uint64_t{1} << j)) last[static_cast<std::size_t>(j)] = r.response[j];
      rec.full(t, j) = last[static_cast<std::size_t>(j)];
    }
    for (int a = 0; a < n; ++a) {
      rec.full(t, m + a) = r.command_m[a];
      if (r.feedback_received & (1U << a)) last[static_cast<std::size_t>(m + a)] = r.feedback_m[a];
      rec.full(t, m + n + a) = last[static_cast<std::size_t>(m + a)];
    }
    if (r.drive_index >= 0) {
      if (rec.first_play_sample < 0) rec.first_play_sample = t;
      ++played;
    }
  }
  rec.window = rec.first_play_sample >= 0 ? rec.full.segment(rec.first_play_sample, played)
                                          : signal::TimeHistory(info, rig_.sample_rate_hz, 0);
  rec.missing_drive_samples = drive_samples_ - played;
  rec.drive_completed = played == drive_samples_;
  rec.ended_in_fault = ended_in_fault_;
  return rec;
}

void write_recording(const Recording& rec, const std::string& path, const std::string& full_path) {
  io::Rpc3WriteOptions o;
  o.floating_point = true;  // responses in SI units as measured; no quantization of a recording
  o.time_type = io::Rpc3TimeType::Response;
  o.operation = "rigdrived";
  o.extra.set("RIGDRIVE_LOST_TICKS", std::to_string(rec.lost_ticks));
  o.extra.set("RIGDRIVE_DRIVE_COMPLETED", rec.drive_completed ? "YES" : "NO");
  o.extra.set("RIGDRIVE_MISSING_SAMPLES", std::to_string(rec.missing_drive_samples));
  o.extra.set("RIGDRIVE_ENDED_IN_FAULT", rec.ended_in_fault ? "YES" : "NO");
  if (rec.window.samples() > 0) {
    io::write_rpc3(path, rec.window, o);
  }
  if (!full_path.empty() && rec.full.samples() > 0) {
    o.extra.set("RIGDRIVE_FIRST_PLAY_SAMPLE", std::to_string(rec.first_play_sample));
    io::write_rpc3(full_path, rec.full, o);
  }
}

}  // namespace rigdrive::daemon
