#include "rigdrive/sim/rig_nodes.hpp"

#include "rigdrive/rt/clock.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace rigdrive::sim {

using namespace rigdrive::can;
using std::chrono::nanoseconds;

namespace {

// The number `text` begins with, as std::stod reads it, and how many characters it took (0: it
// begins with none).
double leading_number(const std::string& text, std::size_t& used) {
  used = 0;
  try {
    return std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
    return 0;
  }
}

double parse_number(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  const double v = leading_number(text, used);
  if (used == 0) throw std::invalid_argument("--fault " + option + ": '" + text + "' is not a number");
  return v;
}

nanoseconds parse_duration(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  const double v = leading_number(text, used);
  const std::string unit = text.substr(used);
  double scale = 0;
  if (unit == "us") scale = 1e3;
  else if (unit == "ms") scale = 1e6;
  else if (unit == "s") scale = 1e9;
  if (used == 0 || scale == 0 || v < 0) {
    throw std::invalid_argument("--fault " + option + ": '" + text + "' is not a duration like 3ms, 500us or 1s");
  }
  return nanoseconds(static_cast<std::int64_t>(std::llround(v * scale)));
}

}  // namespace

void apply_fault_option(FaultInjection& f, const std::string& option) {
  const auto eq = option.find('=');
  if (eq == std::string::npos) {
    throw std::invalid_argument("--fault '" + option + "': expected drop=P, corrupt=P, delay=T, silent=TICK[:NODE] or seed=N");
  }
  const std::string key = option.substr(0, eq), value = option.substr(eq + 1);
  const auto probability = [&] {
    const double p = parse_number(value, option);
    if (p < 0 || p > 1) throw std::invalid_argument("--fault " + option + ": a probability is between 0 and 1");
    return p;
  };
  if (key == "drop") {
    f.drop_probability = probability();
  } else if (key == "corrupt") {
    f.corrupt_crc_probability = probability();
  } else if (key == "delay") {
    f.answer_delay = parse_duration(value, option);
  } else if (key == "silent") {
    const auto colon = value.find(':');
    const double tick = parse_number(value.substr(0, colon), option);
    if (tick < 0) throw std::invalid_argument("--fault " + option + ": the tick must be >= 0");
    f.silent_from_tick = static_cast<std::int64_t>(tick);
    f.silent_node = 0;
    if (colon != std::string::npos) {
      const double node = parse_number(value.substr(colon + 1), option);
      if (node < 1 || (node > max_actuators && node != daq_node)) {
        throw std::invalid_argument("--fault " + option + ": the node is an actuator 1..32 or the DAQ 64");
      }
      f.silent_node = static_cast<int>(node);
    }
  } else if (key == "seed") {
    f.seed = static_cast<std::uint32_t>(parse_number(value, option));
  } else {
    throw std::invalid_argument("--fault '" + option + "': unknown fault '" + key +
                                "' (drop, corrupt, delay, silent, seed)");
  }
}

RigNodes::RigNodes(std::unique_ptr<Plant> plant, Bus& bus, NodeConfig config)
    : plant_(std::move(plant)), bus_(bus), config_(config), rng_(config.faults.seed) {
  if (!plant_) throw std::invalid_argument("RigNodes: no plant");
  if (plant_->actuators() < 1 || plant_->actuators() > max_actuators) {
    throw std::invalid_argument("RigNodes: the plant has " + std::to_string(plant_->actuators()) +
                                " actuators; the protocol serves 1..32");
  }
  if (plant_->responses() > max_response_channels) {
    throw std::invalid_argument("RigNodes: the plant has " + std::to_string(plant_->responses()) +
                                " response channels; the protocol serves up to 64");
  }
  if (!(config_.scale_m > 0)) throw std::invalid_argument("RigNodes: scale_m must be positive");
  actuators_.assign(static_cast<std::size_t>(plant_->actuators()), Actuator{});
  for (auto& a : actuators_) a.target_m = 0;
  setpoints_.assign(actuators_.size(), 0.0);
  positions_.assign(actuators_.size(), 0.0);
  responses_.assign(static_cast<std::size_t>(plant_->responses()), 0.0);
  period_ = nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / plant_->sample_rate())));
  plant_->reset();
}

std::vector<FrameFilter> RigNodes::filters() {
  return {{ids::sync, 0x7FF}, {ids::command_base, 0x780}, {ids::heartbeat_base + host_node, 0x7FF}};
}

bool RigNodes::enabled(int actuator) const {
  return actuators_.at(static_cast<std::size_t>(actuator - 1)).enabled;
}

bool RigNodes::node_silent(int node) const {
  const FaultInjection& f = config_.faults;
  if (f.silent_from_tick < 0 || last_tick_ < f.silent_from_tick) return false;
  return f.silent_node == 0 || f.silent_node == node;
}

void RigNodes::on_frame(const Frame& frame, nanoseconds now) {
  const FrameClass c = classify(frame.id);
  if (c.kind == FrameKind::sync) {
    Sync s;
    if (decode(frame, s) == DecodeError::none) on_sync(s.tick, now);
  } else if (c.kind == FrameKind::command) {
    on_command(frame);
  } else if (c.kind == FrameKind::heartbeat && c.node == host_node) {
    Heartbeat hb;
    if (decode(frame, hb) == DecodeError::none) {
      last_host_heartbeat_ = now;
      host_watch_armed_ = true;
      host_heartbeat_present_ = true;
    }
  }
}

void RigNodes::on_command(const Frame& frame) {
  const FrameClass c = classify(frame.id);
  if (c.node < 1 || c.node > actuators_.size()) return;  // another rig's actuator
  Actuator& a = actuators_[c.node - 1U];
  Command cmd;
  if (decode(frame, cmd) != DecodeError::none) {
    a.bad_command = true;
    a.have_command = false;
    counters_.bad_commands.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if ((cmd.flags & command_flags::estop) != 0) {
    start_fault_reaction(emcy_codes::estop, static_cast<std::uint32_t>(std::max<std::int64_t>(last_tick_, 0)),
                         rt::monotonic_now());
  } else if (fault_ && host_heartbeat_present_ && (cmd.flags & command_flags::enable) == 0) {
    // The host acknowledges the fault by disabling: clear it, stay disabled until ENABLE.
    fault_ = false;
    stopped_ = false;
  }
  a.have_command = true;
  a.command_tick = cmd.tick;
  a.command_counts = cmd.setpoint_counts;
  a.command_flags = cmd.flags;
}

void RigNodes::on_sync(std::uint32_t tick, nanoseconds now) {
  last_tick_ = tick;
  if (node_silent(0) && config_.faults.silent_node == 0) return;  // the whole rig is dead
  counters_.syncs.fetch_add(1, std::memory_order_relaxed);
  seen_sync_ = true;
  last_sync_ = now;
  // Latch COMMAND(t) as the target after sampling (Plant::step samples first).
  if (fault_) {
    update_ramp(now);
  } else {
    for (Actuator& a : actuators_) {
      if (a.have_command && tick_matches(a.command_tick, tick)) {
        counters_.commands_accepted.fetch_add(1, std::memory_order_relaxed);
        a.enabled = (a.command_flags & command_flags::enable) != 0;
        if (a.enabled && (a.command_flags & command_flags::hold) == 0) {
          a.target_m = a.command_counts * config_.scale_m;
        }
      } else {
        a.bad_command = true;
        if (a.have_command) {
          counters_.bad_commands.fetch_add(1, std::memory_order_relaxed);
        } else {
          counters_.missing_commands.fetch_add(1, std::memory_order_relaxed);
        }
      }
    }
  }
  step_plant();
  if (config_.faults.answer_delay > nanoseconds::zero()) std::this_thread::sleep_for(config_.faults.answer_delay);
  const std::uint16_t low = tick_low(tick);
  for (std::size_t i = 0; i < actuators_.size(); ++i) {
    Actuator& a = actuators_[i];
    const bool limit = plant_->at_stroke_limit(static_cast<int>(i));
    if (limit && !a.at_limit) {
      const Frame em = encode(Emcy{static_cast<std::uint8_t>(i + 1), emcy_codes::stroke_limit,
                                   static_cast<std::uint8_t>(feedback_status(a) | feedback_status::limit), tick});
      if (!node_silent(static_cast<int>(i + 1)) && bus_.send(em, config_.send_timeout) == IoResult::ok) {
        counters_.emcy_sent.fetch_add(1, std::memory_order_relaxed);
      }
    }
    a.at_limit = limit;
    if (node_silent(static_cast<int>(i + 1))) continue;
    const double counts = std::clamp(std::round(positions_[i] / config_.scale_m),
                                     static_cast<double>(std::numeric_limits<std::int32_t>::min()),
                                     static_cast<double>(std::numeric_limits<std::int32_t>::max()));
    send_answer(encode(Feedback{static_cast<std::uint8_t>(i + 1), static_cast<std::int32_t>(counts), low,
                                feedback_status(a)}));
  }
  for (Actuator& a : actuators_) {
    a.have_command = false;  // a COMMAND is good for its own tick only
    a.bad_command = false;
  }
  if (!node_silent(daq_node)) {
    for (std::size_t j = 0; j < responses_.size(); ++j) {
      const double v = responses_[j];
      const bool over = !std::isfinite(v) || std::abs(v) > std::numeric_limits<float>::max();
      const std::uint8_t status = over ? response_status::overrange : response_status::valid;
      send_answer(encode(Response{static_cast<std::uint8_t>(j + 1), over ? 0.0F : static_cast<float>(v), low, status}));
    }
  }
}

std::uint8_t RigNodes::feedback_status(const Actuator& a) const {
  std::uint8_t s = 0;
  if (a.enabled) s |= feedback_status::enabled;
  if (fault_) s |= feedback_status::fault;
  if (a.at_limit) s |= feedback_status::limit;
  if (a.bad_command) s |= feedback_status::bad_command;
  return s;
}

void RigNodes::step_plant() {
  for (std::size_t i = 0; i < actuators_.size(); ++i) setpoints_[i] = actuators_[i].target_m;
  plant_->step(setpoints_, positions_, responses_);
}

void RigNodes::send_answer(Frame frame) {
  const FaultInjection& f = config_.faults;
  if (f.drop_probability > 0 && uniform_(rng_) < f.drop_probability) {
    counters_.answers_dropped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (f.corrupt_crc_probability > 0 && uniform_(rng_) < f.corrupt_crc_probability) {
    frame.data[7] = static_cast<std::uint8_t>(frame.data[7] ^ 0x5A);
    counters_.answers_corrupted.fetch_add(1, std::memory_order_relaxed);
  }
  if (bus_.send(frame, config_.send_timeout) == IoResult::ok) {
    counters_.answers_sent.fetch_add(1, std::memory_order_relaxed);
  }
}

void RigNodes::start_fault_reaction(std::uint16_t code, std::uint32_t tick, nanoseconds now) {
  if (fault_) return;
  fault_ = true;
  stopped_ = false;
  fault_start_ = now;
  next_own_step_ = now;
  counters_.fault_reactions.fetch_add(1, std::memory_order_relaxed);
  for (std::size_t i = 0; i < actuators_.size(); ++i) {
    Actuator& a = actuators_[i];
    a.ramp_from_m = a.target_m;
    if (node_silent(static_cast<int>(i + 1))) continue;
    const Frame em = encode(Emcy{static_cast<std::uint8_t>(i + 1), code, feedback_status(a), tick});
    if (bus_.send(em, config_.send_timeout) == IoResult::ok) {
      counters_.emcy_sent.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void RigNodes::update_ramp(nanoseconds now) {
  const double ramp = static_cast<double>(config_.hold_ramp.count());
  const double frac = ramp <= 0 ? 1.0 : std::clamp(static_cast<double>((now - fault_start_).count()) / ramp, 0.0, 1.0);
  for (Actuator& a : actuators_) {
    a.target_m = a.ramp_from_m + (config_.hold_position_m - a.ramp_from_m) * frac;
    if (frac >= 1.0) a.enabled = false;
  }
  if (frac >= 1.0) stopped_ = true;
}

void RigNodes::send_heartbeats() {
  NodeState state = NodeState::pre_operational;
  if (!booted_) state = NodeState::boot;
  else if (stopped_) state = NodeState::stopped;
  else if (seen_sync_) state = NodeState::operational;
  booted_ = true;
  const auto raw = static_cast<std::uint8_t>(state);
  for (std::size_t i = 0; i < actuators_.size(); ++i) {
    if (node_silent(static_cast<int>(i + 1))) continue;
    if (bus_.send(encode(Heartbeat{static_cast<std::uint8_t>(i + 1), raw}), config_.send_timeout) == IoResult::ok) {
      counters_.heartbeats_sent.fetch_add(1, std::memory_order_relaxed);
    }
  }
  if (!responses_.empty() && !node_silent(daq_node)) {
    if (bus_.send(encode(Heartbeat{daq_node, raw}), config_.send_timeout) == IoResult::ok) {
      counters_.heartbeats_sent.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void RigNodes::on_time(nanoseconds now) {
  if (now >= next_heartbeat_) {
    send_heartbeats();
    next_heartbeat_ = next_heartbeat_ == nanoseconds::zero() || now - next_heartbeat_ > config_.heartbeat_period
                          ? now + config_.heartbeat_period
                          : next_heartbeat_ + config_.heartbeat_period;
  }
  if (host_watch_armed_ && host_heartbeat_present_ && now - last_host_heartbeat_ > config_.host_heartbeat_timeout) {
    host_heartbeat_present_ = false;
    start_fault_reaction(emcy_codes::host_heartbeat_lost,
                         static_cast<std::uint32_t>(std::max<std::int64_t>(last_tick_, 0)), now);
  }
  // A silent host sends no SYNC: the fault reaction then runs on the nodes' own clock, and the
  // plant keeps moving after the ramp too (a disabled actuator still settles where it was sent).
  if (fault_ && now - last_sync_ > 2 * period_ && now >= next_own_step_) {
    update_ramp(now);
    step_plant();
    counters_.own_clock_steps.fetch_add(1, std::memory_order_relaxed);
    next_own_step_ = now + period_;
  }
}

void RigNodes::run(std::stop_token stop) {
  Frame frame;
  while (!stop.stop_requested()) {
    nanoseconds now = rt::monotonic_now();
    on_time(now);
    nanoseconds wait = std::min(period_, std::max(nanoseconds::zero(), next_heartbeat_ - now));
    wait = std::min(wait, std::chrono::duration_cast<nanoseconds>(std::chrono::milliseconds(20)));
    const IoResult r = bus_.receive(frame, wait);
    now = rt::monotonic_now();
    if (r == IoResult::ok) {
      on_frame(frame, now);
    } else if (r == IoResult::bus_down || r == IoResult::error) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // reported by state(); no spinning
    }
  }
}

}  // namespace rigdrive::sim
