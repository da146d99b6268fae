#include "rigdrive/daemon/playback_engine.hpp"

#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/rt/clock.hpp"

#include <time.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rigdrive::daemon {

using can::command_flags::enable;
using can::command_flags::estop;

LoadedDrive load_drive(const signal::TimeHistory& drive, const rig::RigConfig& rig) {
  const std::vector<Eigen::Index> columns = rig::map_drive_channels(drive, rig);
  LoadedDrive d;
  d.samples = drive.samples();
  d.actuators = static_cast<int>(columns.size());
  d.setpoints_m.resize(static_cast<std::size_t>(d.samples * d.actuators));
  for (long long k = 0; k < d.samples; ++k) {
    for (int a = 0; a < d.actuators; ++a) {
      d.setpoints_m[static_cast<std::size_t>(k * d.actuators + a)] = drive(k, columns[static_cast<std::size_t>(a)]);
    }
  }
  return d;
}

std::string_view to_string(FaultCause c) noexcept {
  switch (c) {
    case FaultCause::none: return "none";
    case FaultCause::lost_samples: return "lost_samples";
    case FaultCause::heartbeat_lost: return "heartbeat_lost";
    case FaultCause::emcy: return "emcy";
    case FaultCause::bus_down: return "bus_down";
    case FaultCause::bus_off: return "bus_off";
    case FaultCause::feedback_stroke: return "feedback_stroke";
    case FaultCause::node_fault_status: return "node_fault_status";
    case FaultCause::following_error: return "following_error";
    case FaultCause::estop: return "estop";
    case FaultCause::response_abort: return "response_abort";
    case FaultCause::drive_underrun: return "drive_underrun";
  }
  return "?";
}

std::string describe(const FaultEvent& e) {
  std::ostringstream out;
  out.precision(6);
  out << "FAULT at tick " << e.tick << " in " << to_string(e.state) << ": " << to_string(e.cause);
  if (e.node != 0) out << ", node " << static_cast<int>(e.node);
  if (e.channel != 0) out << ", channel " << static_cast<int>(e.channel);
  if (e.cause == FaultCause::emcy) out << ", code 0x" << std::hex << e.code << std::dec;
  if (e.limit != 0.0 || e.value != 0.0) out << ", value " << e.value << " limit " << e.limit;
  if (e.drive_index >= 0) out << ", drive sample " << e.drive_index;
  return out.str();
}

PlaybackEngine::PlaybackEngine(const rig::RigConfig& rig, can::PlaybackSession& session,
                               rt::Handoff<TickRecord>* recorder, rt::Handoff<TickRecord>* telemetry,
                               rt::Handoff<FaultEvent>* faults, rt::Handoff<RequestOutcome>* outcomes)
    : rig_(rig),
      session_(session),
      recorder_(recorder),
      telemetry_(telemetry),
      faults_(faults),
      outcomes_(outcomes),
      requests_(64) {
  rig::validate(rig_);
  n_ = static_cast<int>(rig_.actuators.size());
  m_ = static_cast<int>(rig_.responses.size());
  if (session.config().actuators != n_ || session.config().response_channels != m_) {
    throw std::invalid_argument("PlaybackEngine: the CAN session and the rig configuration disagree on counts");
  }
  for (int a = 0; a < n_; ++a) {
    if (rig_.actuators[static_cast<std::size_t>(a)].node != a + 1) {
      throw std::invalid_argument("rig configuration: actuator \"" + rig_.actuators[static_cast<std::size_t>(a)].name +
                                  "\" must be node " + std::to_string(a + 1) +
                                  " (protocol v1 sessions number actuators 1..N in configuration order)");
    }
    hold_m_[a] = rig_.actuators[static_cast<std::size_t>(a)].hold_position_m;
    command_m_[a] = last_command_m_[a] = hold_m_[a];
  }
  for (int j = 0; j < m_; ++j) {
    if (rig_.responses[static_cast<std::size_t>(j)].channel != j + 1) {
      throw std::invalid_argument("rig configuration: response \"" + rig_.responses[static_cast<std::size_t>(j)].name +
                                  "\" must be channel " + std::to_string(j + 1) +
                                  " (protocol v1 sessions number channels 1..M in configuration order)");
    }
  }
  record_.actuators = static_cast<std::uint8_t>(n_);
  record_.responses = static_cast<std::uint8_t>(m_);
}

bool PlaybackEngine::request(const Request& r) {
  std::lock_guard<std::mutex> lock(request_mutex_);
  return requests_.push(r);
}

void PlaybackEngine::raise(FaultEvent e) noexcept {
  e.state = machine_.state();
  status_.faults.store(status_.faults.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  status_.last_fault_node.store(e.node, std::memory_order_relaxed);
  status_.last_fault_channel.store(e.channel, std::memory_order_relaxed);
  status_.last_fault_drive_index.store(e.drive_index, std::memory_order_relaxed);
  status_.last_fault_value.store(e.value, std::memory_order_relaxed);
  status_.last_fault_limit.store(e.limit, std::memory_order_relaxed);
  status_.last_fault_tick.store(e.tick, std::memory_order_relaxed);
  status_.last_fault.store(e.cause, std::memory_order_release);
  if (faults_ != nullptr) faults_->push(e);
  const bool was_moving = machine_.current().moving;
  const bool was_ramping_out = machine_.state() == PlaybackState::ramp_out;
  if (e.cause == FaultCause::estop) {
    machine_.apply(PlaybackEvent::estop);
    estop_ticks_left_ = 3;
    return;
  }
  if (!machine_.apply(PlaybackEvent::fault)) return;
  if (was_moving && !was_ramping_out) start_ramp_out();
}

void PlaybackEngine::start_ramp_out() noexcept {
  ramp_.start(command_m_, hold_m_, n_, rig_.ramp_ticks(rig_.ramp_out_s));
}

std::string_view to_string(RequestKind k) noexcept {
  switch (k) {
    case RequestKind::arm: return "arm";
    case RequestKind::start: return "start";
    case RequestKind::stop: return "stop";
    case RequestKind::estop: return "estop";
    case RequestKind::reset: return "reset";
    case RequestKind::disarm: return "disarm";
  }
  return "?";
}

void PlaybackEngine::handle(const Request& r) noexcept {
  const PlaybackState before = machine_.state();
  bool ok = false;
  bool bad_drive = false;
  switch (r.kind) {
    case RequestKind::arm:
      if (r.drive == nullptr || r.drive->actuators != n_ || r.drive->samples < 1) {
        bad_drive = true;
        break;
      }
      ok = machine_.apply(PlaybackEvent::arm);
      if (ok) {
        drive_ = r.drive;
        drive_index_ = 0;
        session_.arm();
        session_fault_seen_ = false;
        for (int a = 0; a < n_; ++a) command_m_[a] = last_command_m_[a] = hold_m_[a];
        for (int j = 0; j < m_; ++j) beyond_warning_[j] = beyond_abort_[j] = 0;
        status_.drive_samples.store(drive_->samples, std::memory_order_relaxed);
      }
      break;
    case RequestKind::start:
      if (drive_ != nullptr && drive_->stream != nullptr && drive_->stream->peek() == nullptr) break;  // nothing to play yet
      ok = machine_.apply(PlaybackEvent::start);
      if (ok) {
        const double* first = drive_->stream != nullptr ? drive_->stream->peek()->setpoints_m : drive_->setpoints_m.data();
        if (rig_.ramp_in_s > 0.0) {
          ramp_.start(hold_m_, first, n_, rig_.ramp_ticks(rig_.ramp_in_s));
        } else {
          machine_.apply(PlaybackEvent::ramp_done);  // drive_check made sure sample 0 is the hold
        }
      }
      break;
    case RequestKind::stop: {
      const bool moving = machine_.current().moving && machine_.state() != PlaybackState::ramp_out;
      ok = machine_.apply(PlaybackEvent::stop);
      if (ok && moving) start_ramp_out();
      break;
    }
    case RequestKind::estop: {
      FaultEvent e;
      e.tick = session_.next_tick();
      e.cause = FaultCause::estop;
      raise(e);
      ok = true;
      break;
    }
    case RequestKind::reset:
      if (waiting_reset_) break;  // one reset waits at a time: a second is refused
      if (estop_ticks_left_ > 0 && machine_.state() == PlaybackState::fault) {
        waiting_reset_ = r;  // answered when handled, once the ESTOP frames are out
        return;
      }
      ok = machine_.apply(PlaybackEvent::reset);
      if (ok) {
        status_.last_fault.store(FaultCause::none, std::memory_order_relaxed);
        status_.last_fault_tick.store(0, std::memory_order_relaxed);
        status_.last_fault_node.store(0, std::memory_order_relaxed);
        status_.last_fault_channel.store(0, std::memory_order_relaxed);
        status_.last_fault_drive_index.store(-1, std::memory_order_relaxed);
        status_.last_fault_value.store(0.0, std::memory_order_relaxed);
        status_.last_fault_limit.store(0.0, std::memory_order_relaxed);
      }
      break;
    case RequestKind::disarm:
      ok = machine_.apply(PlaybackEvent::disarm);
      break;
  }
  if (!ok) status_.refused_requests.store(status_.refused_requests.load(std::memory_order_relaxed) + 1,
                                          std::memory_order_relaxed);
  // The state is published before the outcome, so a waiter woken by the outcome reads a state
  // at least as new as the one the outcome names.
  status_.state.store(machine_.state(), std::memory_order_relaxed);
  if (outcomes_ != nullptr && r.id != 0) {
    RequestOutcome o;
    o.id = r.id;
    o.kind = r.kind;
    o.done = ok;
    o.refusal = ok ? Refusal::none : (bad_drive ? Refusal::bad_drive : Refusal::not_allowed);
    o.before = before;
    o.after = machine_.state();
    o.tick = session_.next_tick();
    outcomes_->push(o);  // full only if nobody consumes: the waiter then times out, as it should
  }
}

void PlaybackEngine::tick() noexcept {
  const auto reset_applied = [this](const Request& r) {
    const bool was_fault = machine_.state() == PlaybackState::fault;
    handle(r);
    return r.kind == RequestKind::reset && was_fault && machine_.state() == PlaybackState::idle;
  };
  bool reset = false;
  if (waiting_reset_ && estop_ticks_left_ == 0) {
    const Request waiting = *waiting_reset_;
    waiting_reset_.reset();
    reset = reset_applied(waiting);
  }
  // After a reset, further requests wait for the next tick: this one sends the disabled COMMAND.
  Request r;
  while (!reset && requests_.pop(r)) reset = reset_applied(r);

  const PlaybackState tick_state = machine_.state();
  std::uint8_t flags = 0;
  std::int64_t drive_index = -1;
  for (int a = 0; a < n_; ++a) last_command_m_[a] = command_m_[a];
  switch (rules(tick_state).command) {
    case CommandSource::none:
      // Nodes disabled: the setpoint is informative only; keep the last command.
      break;
    case CommandSource::hold:
      for (int a = 0; a < n_; ++a) command_m_[a] = hold_m_[a];
      break;
    case CommandSource::ramp: {
      const bool last = ramp_.next(command_m_);
      if (last) machine_.apply(PlaybackEvent::ramp_done);
      break;
    }
    case CommandSource::drive: {
      if (drive_->stream != nullptr) {
        play_stream_row(drive_index);
        break;
      }
      const double* row = drive_->setpoints_m.data() + drive_index_ * n_;
      for (int a = 0; a < n_; ++a) command_m_[a] = row[a];
      drive_index = drive_index_;
      ++drive_index_;
      status_.drive_index.store(drive_index, std::memory_order_relaxed);
      if (drive_index_ >= drive_->samples) {
        machine_.apply(PlaybackEvent::drive_end);
        start_ramp_out();
      }
      break;
    }
  }
  if (rules(tick_state).nodes_enabled) flags |= enable;
  if (estop_ticks_left_ > 0) {
    flags = estop;
    --estop_ticks_left_;
  }
  for (int a = 0; a < n_; ++a) {
    counts_[a] = static_cast<std::int32_t>(std::lround(command_m_[a] / rig_.actuators[static_cast<std::size_t>(a)].scale_m));
  }
  const can::TickSample& s = session_.run_tick(std::span<const std::int32_t>(counts_, static_cast<std::size_t>(n_)), flags);

  const bool active = rules(tick_state).nodes_enabled;
  if (active) check_answers(s, tick_state);
  record_.response_warning = 0;
  if (active) check_responses(s, drive_index);

  record_.tick = s.tick;
  record_.monotonic_ns = rt::monotonic_now().count();
  timespec wall{};
  clock_gettime(CLOCK_REALTIME, &wall);
  record_.utime_us = static_cast<std::int64_t>(wall.tv_sec) * 1000000 + wall.tv_nsec / 1000;
  record_.state = tick_state;
  record_.drive_index = drive_index;
  record_.complete = s.complete;
  record_.command_flags = flags;
  record_.feedback_received = 0;
  record_.response_received = 0;
  for (int a = 0; a < n_; ++a) {
    record_.command_m[a] = command_m_[a];
    if (s.feedback_received[static_cast<std::size_t>(a)]) {
      record_.feedback_received |= 1U << a;
      record_.feedback_m[a] = s.positions_counts[static_cast<std::size_t>(a)] * rig_.actuators[static_cast<std::size_t>(a)].scale_m;
      record_.feedback_status[a] = s.feedback_status[static_cast<std::size_t>(a)];
    }
  }
  for (int j = 0; j < m_; ++j) {
    if (s.response_received[static_cast<std::size_t>(j)]) {
      record_.response_received |= std::uint64_t{1} << j;
      record_.response[j] = s.responses[static_cast<std::size_t>(j)];
      record_.response_status[j] = s.response_status[static_cast<std::size_t>(j)];
    }
  }
  if (recorder_ != nullptr) recorder_->push(record_);
  if (telemetry_ != nullptr) telemetry_->push(record_);

  status_.state.store(machine_.state(), std::memory_order_relaxed);
  status_.tick.store(s.tick, std::memory_order_relaxed);
  status_.ticks.store(status_.ticks.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (active && !s.complete) {
    status_.lost_ticks.store(status_.lost_ticks.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  if (!rules(machine_.state()).moving) status_.drive_index.store(-1, std::memory_order_relaxed);
}

// One row of a streamed drive: the command, or an underrun fault that ramps out from the last one.
void PlaybackEngine::play_stream_row(std::int64_t& drive_index) noexcept {
  StreamRow row;
  if (!drive_->stream->pop(row)) {
    FaultEvent e;
    e.tick = session_.next_tick();
    e.cause = FaultCause::drive_underrun;
    e.value = static_cast<double>(drive_index_);
    raise(e);
    return;
  }
  for (int a = 0; a < n_; ++a) command_m_[a] = row.setpoints_m[a];
  drive_index = drive_index_;
  ++drive_index_;
  status_.drive_index.store(drive_index, std::memory_order_relaxed);
  if (row.last) {
    machine_.apply(PlaybackEvent::drive_end);
    start_ramp_out();
  }
}

void PlaybackEngine::check_answers(const can::TickSample& s, PlaybackState tick_state) noexcept {
  (void)tick_state;
  const can::FaultRecord& f = session_.fault();
  if (f.kind != can::SessionFault::none && !session_fault_seen_) {
    session_fault_seen_ = true;
    FaultEvent e;
    e.tick = f.tick;
    e.node = f.node;
    e.channel = f.channel;
    e.code = f.error_code;
    switch (f.kind) {
      case can::SessionFault::node_silent: e.cause = FaultCause::lost_samples; break;
      case can::SessionFault::node_heartbeat_lost: e.cause = FaultCause::heartbeat_lost; break;
      case can::SessionFault::emcy: e.cause = FaultCause::emcy; break;
      case can::SessionFault::bus_down: e.cause = FaultCause::bus_down; break;
      case can::SessionFault::bus_off: e.cause = FaultCause::bus_off; break;
      case can::SessionFault::none: break;
    }
    e.value = static_cast<double>(rig_.max_consecutive_lost);
    if (e.cause != FaultCause::lost_samples) e.value = 0;
    raise(e);
  }
  for (int a = 0; a < n_; ++a) {
    if (!s.feedback_received[static_cast<std::size_t>(a)]) continue;
    const rig::ActuatorConfig& cfg = rig_.actuators[static_cast<std::size_t>(a)];
    const double pos = s.positions_counts[static_cast<std::size_t>(a)] * cfg.scale_m;
    const std::uint8_t st = s.feedback_status[static_cast<std::size_t>(a)];
    FaultEvent e;
    e.tick = s.tick;
    e.node = static_cast<std::uint8_t>(a + 1);
    if (pos > cfg.stroke_max_m || pos < cfg.stroke_min_m) {
      e.cause = FaultCause::feedback_stroke;
      e.value = pos;
      e.limit = pos > cfg.stroke_max_m ? cfg.stroke_max_m : cfg.stroke_min_m;
    } else if ((st & (can::feedback_status::fault | can::feedback_status::interlock)) != 0) {
      e.cause = FaultCause::node_fault_status;
      e.value = st;
    } else if (cfg.max_following_error_m > 0.0 && std::fabs(pos - last_command_m_[a]) > cfg.max_following_error_m) {
      // FEEDBACK(t) is measured at SYNC(t), when the node still follows COMMAND(t-1).
      e.cause = FaultCause::following_error;
      e.value = pos - last_command_m_[a];
      e.limit = cfg.max_following_error_m;
    }
    if (e.cause != FaultCause::none) {
      // One feedback fault per tick is enough to ramp out; further ones are the same event.
      if (!machine_.fault_latched()) raise(e);
      return;
    }
  }
}

// A level counts only measured samples: a lost answer (held value) neither counts nor ends an
// excursion. |NaN| counts as beyond. A warning is marked once per excursion, on the sample that
// completes warning_count; an abort raises once, the first channel to complete abort_count.
void PlaybackEngine::check_responses(const can::TickSample& s, std::int64_t drive_index) noexcept {
  for (int j = 0; j < m_; ++j) {
    if (!s.response_received[static_cast<std::size_t>(j)]) continue;
    const rig::ResponseChannelConfig& cfg = rig_.responses[static_cast<std::size_t>(j)];
    const double v = s.responses[static_cast<std::size_t>(j)];
    if (cfg.warning_level > 0.0) {
      if (std::fabs(v) <= cfg.warning_level) {
        beyond_warning_[j] = 0;
      } else if (beyond_warning_[j] <= cfg.warning_count && ++beyond_warning_[j] == cfg.warning_count) {
        record_.response_warning |= std::uint64_t{1} << j;
        status_.response_warnings.store(status_.response_warnings.load(std::memory_order_relaxed) + 1,
                                        std::memory_order_relaxed);
      }
    }
    if (cfg.abort_level > 0.0) {
      if (std::fabs(v) <= cfg.abort_level) {
        beyond_abort_[j] = 0;
      } else if (beyond_abort_[j] <= cfg.abort_count && ++beyond_abort_[j] == cfg.abort_count &&
                 !machine_.fault_latched()) {
        FaultEvent e;
        e.tick = s.tick;
        e.cause = FaultCause::response_abort;
        e.channel = static_cast<std::uint8_t>(j + 1);
        e.value = v;
        e.limit = cfg.abort_level;
        e.drive_index = drive_index;
        raise(e);
      }
    }
  }
}

}  // namespace rigdrive::daemon

namespace rigdrive::daemon {
can::SessionConfig session_config(const rig::RigConfig& rig, double realtime_window) {
  can::SessionConfig c;
  c.actuators = static_cast<int>(rig.actuators.size());
  c.response_channels = static_cast<int>(rig.responses.size());
  c.sample_rate_hz = rig.sample_rate_hz;
  c.bit_rate = rig.bit_rate;
  c.pacing = can::Pacing::lockstep;
  const double window_s = rig.pacing == rig::Pacing::realtime ? realtime_window * rig.period_s() : rig.lockstep_timeout_s;
  c.lockstep_timeout = std::chrono::nanoseconds(static_cast<std::int64_t>(window_s * 1e9));
  c.max_consecutive_losses = rig.max_consecutive_lost;
  c.node_heartbeat_timeout = std::chrono::nanoseconds(static_cast<std::int64_t>(rig.heartbeat_timeout_s * 1e9));
  return c;
}
}  // namespace rigdrive::daemon
