#include "rigdrive/daemon/recorder.hpp"

#include <cmath>
#include <filesystem>

namespace rigdrive::daemon {

io::Rpc3Header recording_records(const Recording& rec) {
  io::Rpc3Header h;
  h.set("RIGDRIVE_LOST_TICKS", std::to_string(rec.lost_ticks));
  h.set("RIGDRIVE_DRIVE_COMPLETED", rec.drive_completed ? "YES" : "NO");
  h.set("RIGDRIVE_MISSING_SAMPLES", std::to_string(rec.missing_drive_samples));
  h.set("RIGDRIVE_ENDED_IN_FAULT", rec.ended_in_fault ? "YES" : "NO");
  h.set("RIGDRIVE_FIRST_PLAY_SAMPLE", std::to_string(rec.first_play_sample));
  h.set("RIGDRIVE_RESPONSE_WARNINGS", std::to_string(rec.warnings_total));
  return h;
}

Recorder::Recorder(const rig::RigConfig& rig, long long drive_samples, RecordingFile file)
    : rig_(rig),
      drive_samples_(drive_samples),
      n_(static_cast<int>(rig.actuators.size())),
      m_(static_cast<int>(rig.responses.size())) {
  for (const auto& r : rig_.responses) info_.push_back({r.name, r.unit});
  for (const auto& a : rig_.actuators) info_.push_back({"CMD_" + a.name, "m"});
  for (const auto& a : rig_.actuators) info_.push_back({"FB_" + a.name, "m"});
  const auto width = static_cast<std::size_t>(m_ + 2 * n_);
  last_.assign(width, 0.0);
  for (int a = 0; a < n_; ++a) last_[static_cast<std::size_t>(m_ + n_ + a)] = rig_.actuators[static_cast<std::size_t>(a)].hold_position_m;
  row_.assign(width, 0.0);
  // The window is what the client gets back; sized once, no reallocation while playing.
  window_ = signal::TimeHistory(info_, rig_.sample_rate_hz, static_cast<Eigen::Index>(drive_samples));
  // Ramps plus the drive plus slack: the expected length of the full record.
  const long long expected = drive_samples + rig.ramp_ticks(rig.ramp_in_s) + 2 * rig.ramp_ticks(rig.ramp_out_s) + 64;
  if (file.path.empty()) {
    full_rows_.reserve(static_cast<std::size_t>(expected) * width);
    return;
  }
  io::Rpc3StreamOptions o;
  o.time_type = io::Rpc3TimeType::Response;
  o.operation = "rigdrived";
  o.reserve_samples = expected;  // no growth (see rpc3_stream.hpp) for a playback as planned
  Recording so_far;
  so_far.missing_drive_samples = drive_samples;
  o.extra = recording_records(so_far);
  file_ = std::make_unique<io::Rpc3StreamWriter>(file.path, info_, rig_.sample_rate_hz, std::move(o));
  file_path_ = file.path;
  flush_every_ = std::max(1LL, std::llround(file.flush_interval_s * rig_.sample_rate_hz));
}

// A recorder that never saw an enabled tick (the drive was refused at arming) leaves no file: an
// empty partial recording would only look like a crash.
Recorder::~Recorder() {
  if (file_ && full_samples_ == 0) {
    const std::string partial = file_->partial_path();
    file_.reset();
    std::error_code ec;
    std::filesystem::remove(partial, ec);
  }
}

void Recorder::record_file_error(const std::exception& e) {
  if (file_error_.empty()) file_error_ = e.what();
  file_.reset();  // what was flushed stays in the partial file
}

void Recorder::update_file_records() {
  Recording now;
  now.lost_ticks = lost_ticks_;
  now.first_play_sample = first_play_sample_;
  now.missing_drive_samples = drive_samples_ - played_;
  now.drive_completed = played_ == drive_samples_;
  now.ended_in_fault = ended_in_fault_;
  now.warnings_total = warnings_total_;
  const io::Rpc3Header records = recording_records(now);
  for (const auto& r : records.records()) file_->set_record(r.key, r.value);
}

bool Recorder::add(const TickRecord& r) {
  if (finished_) return false;
  const bool enabled = rules(r.state).nodes_enabled;
  if (!started_) {
    if (!enabled) return false;
    started_ = true;
    first_tick_ = r.tick;
  }
  if (!enabled) {
    finished_ = true;
    ended_in_fault_ = r.state == PlaybackState::fault;
    if (file_) {
      try {
        update_file_records();
        file_->close();
        file_done_ = file_->path();
        file_.reset();
      } catch (const std::exception& e) {
        record_file_error(e);
      }
    }
    return true;
  }
  if (!r.complete) ++lost_ticks_;
  for (int j = 0; j < m_ && r.response_warning != 0; ++j) {
    if ((r.response_warning & (std::uint64_t{1} << j)) == 0) continue;
    ++warnings_total_;
    if (warnings_.size() < max_listed_warnings) warnings_.push_back({j, r.tick, r.drive_index, r.response[j]});
  }
  for (int j = 0; j < m_; ++j) {
    if (r.response_received & (std::uint64_t{1} << j)) last_[static_cast<std::size_t>(j)] = r.response[j];
    row_[static_cast<std::size_t>(j)] = last_[static_cast<std::size_t>(j)];
  }
  for (int a = 0; a < n_; ++a) {
    const auto fb = static_cast<std::size_t>(m_ + n_ + a);
    row_[static_cast<std::size_t>(m_ + a)] = r.command_m[a];
    if (r.feedback_received & (1U << a)) last_[fb] = r.feedback_m[a];
    row_[fb] = last_[fb];
  }
  if (r.drive_index >= 0 && played_ < drive_samples_) {
    if (first_play_sample_ < 0) first_play_sample_ = full_samples_;
    for (std::size_t k = 0; k < row_.size(); ++k) {
      window_(static_cast<Eigen::Index>(played_), static_cast<Eigen::Index>(k)) = row_[k];
    }
    ++played_;
  }
  ++full_samples_;
  if (file_) {
    try {
      file_->append(row_);
      if (full_samples_ % flush_every_ == 0) {
        update_file_records();
        file_->flush();
      }
    } catch (const std::exception& e) {
      record_file_error(e);
    }
  } else if (file_path_.empty()) {
    full_rows_.insert(full_rows_.end(), row_.begin(), row_.end());
  }
  return false;
}

Recording Recorder::result() const {
  Recording rec;
  const auto width = static_cast<Eigen::Index>(row_.size());
  const auto rows = file_path_.empty() ? static_cast<Eigen::Index>(full_samples_) : Eigen::Index{0};
  rec.full = signal::TimeHistory(info_, rig_.sample_rate_hz, rows);
  for (Eigen::Index t = 0; t < rows; ++t) {
    for (Eigen::Index k = 0; k < width; ++k) rec.full(t, k) = full_rows_[static_cast<std::size_t>(t * width + k)];
  }
  rec.window = played_ == drive_samples_ ? window_ : window_.segment(0, static_cast<Eigen::Index>(played_));
  rec.full_samples = full_samples_;
  rec.first_play_sample = first_play_sample_;
  rec.lost_ticks = lost_ticks_;
  rec.missing_drive_samples = drive_samples_ - played_;
  rec.drive_completed = played_ == drive_samples_;
  rec.ended_in_fault = ended_in_fault_;
  rec.first_tick = first_tick_;
  rec.warnings = warnings_;
  rec.warnings_total = warnings_total_;
  rec.file = file_done_;
  rec.file_error = file_error_;
  return rec;
}

}  // namespace rigdrive::daemon
