#include "rigdrive/can/playback_session.hpp"

#include "rigdrive/can/bus_load.hpp"

#include <cerrno>
#include <cmath>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <string>

namespace rigdrive::can {
namespace {

void sleep_until(std::chrono::nanoseconds deadline) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline.count() % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

std::string_view to_string(SessionFault f) noexcept {
  switch (f) {
    case SessionFault::none: return "none";
    case SessionFault::node_silent: return "node silent";
    case SessionFault::node_heartbeat_lost: return "node heartbeat lost";
    case SessionFault::emcy: return "EMCY";
    case SessionFault::bus_down: return "bus down";
    case SessionFault::bus_off: return "bus off";
  }
  return "unknown";
}

void validate(const SessionConfig& c) {
  // compute_bus_load checks the counts and the rate.
  require_bus_load_fits({c.actuators, c.response_channels, c.sample_rate_hz, c.bit_rate, true});
  if (c.max_consecutive_losses < 1) {
    throw std::invalid_argument("session: max_consecutive_losses must be at least 1");
  }
  if (c.lockstep_timeout <= std::chrono::nanoseconds::zero() ||
      c.heartbeat_period <= std::chrono::nanoseconds::zero() ||
      c.node_heartbeat_timeout <= std::chrono::nanoseconds::zero()) {
    throw std::invalid_argument("session: timeouts and the heartbeat period must be positive");
  }
}

std::vector<FrameFilter> host_filters() {
  return {
      {ids::feedback_base, 0x780},   // 0x180..0x1FF
      {ids::response_base, 0x780},   // 0x280..0x2FF
      {ids::emcy_base, 0x780},       // 0x080..0x0FF (SYNC is ours: ignored by handle)
      {ids::heartbeat_base, 0x780},  // 0x700..0x77F
  };
}

PlaybackSession::PlaybackSession(Bus& bus, SessionConfig config) : bus_(bus), config_(config) {
  validate(config_);
  period_ = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / config_.sample_rate_hz)));
  const auto n = static_cast<std::size_t>(config_.actuators);
  const auto m = static_cast<std::size_t>(config_.response_channels);
  positions_.assign(n, 0);
  feedback_status_.assign(n, 0);
  feedback_received_.assign(n, 0);
  responses_.assign(m, 0.0F);
  response_status_.assign(m, 0);
  response_received_.assign(m, 0);
  consecutive_feedback_losses_.assign(n, 0);
  consecutive_response_losses_.assign(m, 0);
  node_heartbeat_seen_.assign(n + 1, std::chrono::nanoseconds::zero());
  sample_.positions_counts = positions_;
  sample_.feedback_status = feedback_status_;
  sample_.feedback_received = feedback_received_;
  sample_.responses = responses_;
  sample_.response_status = response_status_;
  sample_.response_received = response_received_;
}

void PlaybackSession::arm() noexcept {
  tick_ = 0;
  counters_ = {};
  fault_ = {};
  const auto now = rt::monotonic_now();
  for (auto& seen : node_heartbeat_seen_) seen = now;  // a grace period of one timeout
  for (auto& c : consecutive_feedback_losses_) c = 0;
  for (auto& c : consecutive_response_losses_) c = 0;
  last_host_heartbeat_ = now - config_.heartbeat_period;  // send one at once
  service_heartbeats(now);
  next_start_ = now;
}

void PlaybackSession::record_fault(SessionFault kind, std::uint8_t node, std::uint8_t channel,
                                   std::uint16_t code) noexcept {
  if (fault_.kind != SessionFault::none) return;  // keep the first cause
  fault_ = {kind, node, channel, tick_, code};
}

void PlaybackSession::service_heartbeats(std::chrono::nanoseconds now) noexcept {
  if (host_heartbeat_on_ && now - last_host_heartbeat_ >= config_.heartbeat_period) {
    const Frame hb = encode(Heartbeat{host_node, static_cast<std::uint8_t>(NodeState::operational)});
    if (bus_.send(hb, config_.send_timeout) != IoResult::ok) ++counters_.send_failures;
    last_host_heartbeat_ = now;
  }
  if (!config_.watch_node_heartbeats) return;
  for (std::size_t i = 0; i < node_heartbeat_seen_.size(); ++i) {
    if (now - node_heartbeat_seen_[i] > config_.node_heartbeat_timeout) {
      const bool daq = i == static_cast<std::size_t>(config_.actuators);
      if (daq && config_.response_channels == 0) continue;
      record_fault(SessionFault::node_heartbeat_lost, daq ? daq_node : static_cast<std::uint8_t>(i + 1), 0, 0);
    }
  }
}

const TickSample& PlaybackSession::run_tick(std::span<const std::int32_t> setpoints_counts,
                                            std::uint8_t flags) noexcept {
  if (config_.pacing == Pacing::realtime) {
    sleep_until(next_start_);
    const auto now = rt::monotonic_now();
    if (now - next_start_ > period_) {
      // More than a period late: skip ahead instead of bursting ticks to catch up.
      ++counters_.overruns;
      next_start_ = now;
    }
  }
  const auto start = config_.pacing == Pacing::realtime ? next_start_ : rt::monotonic_now();
  service_heartbeats(start);
  for (auto& r : feedback_received_) r = 0;
  for (auto& r : response_received_) r = 0;
  outstanding_ = config_.actuators + config_.response_channels;
  const std::uint16_t low = tick_low(tick_);
  const auto sent = [this](const Frame& f) {
    const IoResult r = bus_.send(f, config_.send_timeout);
    if (r == IoResult::ok) return;
    ++counters_.send_failures;
    if (r == IoResult::bus_down) record_fault(SessionFault::bus_down, 0, 0, 0);
  };
  for (int a = 0; a < config_.actuators; ++a) {
    sent(encode(Command{static_cast<std::uint8_t>(a + 1), setpoints_counts[a], low, flags}));
  }
  sent(encode(Sync{tick_}));
  const auto deadline = config_.pacing == Pacing::realtime ? start + period_ : start + config_.lockstep_timeout;
  collect(deadline);
  close_tick();
  if (config_.pacing == Pacing::realtime) next_start_ += period_;
  return sample_;
}

void PlaybackSession::collect(std::chrono::nanoseconds deadline) noexcept {
  Frame f;
  while (outstanding_ > 0) {
    const auto now = rt::monotonic_now();
    if (now >= deadline) break;
    const IoResult r = bus_.receive(f, deadline - now);
    if (r == IoResult::ok) {
      handle(f, rt::monotonic_now());
    } else if (r == IoResult::bus_down) {
      record_fault(SessionFault::bus_down, 0, 0, 0);
      break;  // reported, not spun on: the tick's answers are lost
    } else if (r == IoResult::timeout) {
      break;
    } else {
      break;  // a socket error: the tick closes with what arrived
    }
  }
  if (bus_.state() == BusState::bus_off) record_fault(SessionFault::bus_off, 0, 0, 0);
  // Drain what else is already queued (heartbeats, EMCY) without waiting. The kernel reports an
  // interface going down once, to whichever receive comes first: this one counts too.
  for (;;) {
    const IoResult r = bus_.receive(f, std::chrono::nanoseconds::zero());
    if (r == IoResult::ok) {
      handle(f, rt::monotonic_now());
      continue;
    }
    if (r == IoResult::bus_down) record_fault(SessionFault::bus_down, 0, 0, 0);
    break;
  }
  if (bus_.state() == BusState::down) record_fault(SessionFault::bus_down, 0, 0, 0);
}

void PlaybackSession::handle(const Frame& f, std::chrono::nanoseconds now) noexcept {
  const FrameClass c = classify(f.id);
  switch (c.kind) {
    case FrameKind::feedback: {
      Feedback fb;
      const DecodeError e = decode(f, fb);
      if (e == DecodeError::bad_crc) { ++counters_.bad_crc; return; }
      if (e != DecodeError::none) { ++counters_.other_decode_errors; return; }
      if (fb.actuator > config_.actuators) return;  // not part of this rig configuration
      if (!tick_matches(fb.tick, tick_)) { ++counters_.late_frames; return; }
      const std::size_t i = fb.actuator - 1U;
      if (feedback_received_[i]) { ++counters_.duplicate_frames; return; }
      feedback_received_[i] = 1;
      positions_[i] = fb.position_counts;
      feedback_status_[i] = fb.status;
      --outstanding_;
      return;
    }
    case FrameKind::response: {
      Response rs;
      const DecodeError e = decode(f, rs);
      if (e == DecodeError::bad_crc) { ++counters_.bad_crc; return; }
      if (e != DecodeError::none) { ++counters_.other_decode_errors; return; }
      if (rs.channel > config_.response_channels) return;
      if (!tick_matches(rs.tick, tick_)) { ++counters_.late_frames; return; }
      const std::size_t j = rs.channel - 1U;
      if (response_received_[j]) { ++counters_.duplicate_frames; return; }
      response_received_[j] = 1;
      responses_[j] = rs.value;
      response_status_[j] = rs.status;
      --outstanding_;
      return;
    }
    case FrameKind::heartbeat: {
      Heartbeat hb;
      if (decode(f, hb) != DecodeError::none) { ++counters_.other_decode_errors; return; }
      if (hb.node >= 1 && hb.node <= config_.actuators) node_heartbeat_seen_[hb.node - 1U] = now;
      if (hb.node == daq_node) node_heartbeat_seen_[static_cast<std::size_t>(config_.actuators)] = now;
      return;
    }
    case FrameKind::emcy: {
      Emcy em;
      if (decode(f, em) != DecodeError::none) { ++counters_.other_decode_errors; return; }
      ++counters_.emcy_frames;
      last_emcy_ = em;
      record_fault(SessionFault::emcy, em.actuator, 0, em.error_code);
      return;
    }
    default:
      return;  // SYNC/COMMAND (our own, or another host's) are not answers
  }
}

void PlaybackSession::close_tick() noexcept {
  bool complete = true;
  for (int a = 0; a < config_.actuators; ++a) {
    if (feedback_received_[a]) {
      consecutive_feedback_losses_[a] = 0;
      continue;
    }
    complete = false;
    ++counters_.lost_feedback;
    if (++consecutive_feedback_losses_[a] >= config_.max_consecutive_losses) {
      record_fault(SessionFault::node_silent, static_cast<std::uint8_t>(a + 1), 0, 0);
    }
  }
  for (int j = 0; j < config_.response_channels; ++j) {
    if (response_received_[j]) {
      consecutive_response_losses_[j] = 0;
      continue;
    }
    complete = false;
    ++counters_.lost_responses;
    if (++consecutive_response_losses_[j] >= config_.max_consecutive_losses) {
      record_fault(SessionFault::node_silent, daq_node, static_cast<std::uint8_t>(j + 1), 0);
    }
  }
  sample_.tick = tick_;
  sample_.complete = complete;
  ++counters_.ticks;
  if (complete) ++counters_.complete_ticks;
  ++tick_;
}

}  // namespace rigdrive::can
