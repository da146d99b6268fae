#include "rigdrive/can/bus_load.hpp"

#include "rigdrive/can/protocol.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rigdrive::can {

BusLoad compute_bus_load(const BusLoadConfig& c) {
  if (c.actuators < 1 || c.actuators > max_actuators) {
    throw std::invalid_argument("bus load: actuator count " + std::to_string(c.actuators) +
                                " is outside 1.." + std::to_string(max_actuators));
  }
  if (c.response_channels < 0 || c.response_channels > max_response_channels) {
    throw std::invalid_argument("bus load: response channel count " +
                                std::to_string(c.response_channels) + " is outside 0.." +
                                std::to_string(max_response_channels));
  }
  if (!(c.sample_rate_hz > 0) || !std::isfinite(c.sample_rate_hz) || !(c.bit_rate > 0)) {
    throw std::invalid_argument("bus load: sample rate and bit rate must be positive");
  }
  const int eight_byte_frames = 2 * c.actuators + c.response_channels;  // COMMAND+FEEDBACK+RESPONSE
  BusLoad load;
  load.nominal_bits_per_tick = eight_byte_frames * frame_bits_nominal(8) + frame_bits_nominal(4);
  load.worst_bits_per_tick = eight_byte_frames * frame_bits_worst(8) + frame_bits_worst(4);
  load.nominal_bits_per_s = load.nominal_bits_per_tick * c.sample_rate_hz;
  load.worst_bits_per_s = load.worst_bits_per_tick * c.sample_rate_hz;
  if (c.include_heartbeats) {
    const int heartbeat_nodes = c.actuators + 2;  // actuators, DAQ, host
    load.nominal_bits_per_s += heartbeat_nodes * frame_bits_nominal(1) / heartbeat_period_s;
    load.worst_bits_per_s += heartbeat_nodes * frame_bits_worst(1) / heartbeat_period_s;
  }
  load.nominal_fraction = load.nominal_bits_per_s / c.bit_rate;
  load.worst_fraction = load.worst_bits_per_s / c.bit_rate;
  return load;
}

std::string describe(const BusLoadConfig& c, const BusLoad& load) {
  char text[200];
  std::snprintf(text, sizeof text,
                "%d actuators + %d responses at %g Hz, %g kbit/s: %.1f %% nominal, %.1f %% worst case",
                c.actuators, c.response_channels, c.sample_rate_hz, c.bit_rate / 1e3,
                100 * load.nominal_fraction, 100 * load.worst_fraction);
  return text;
}

void require_bus_load_fits(const BusLoadConfig& c) {
  const BusLoad load = compute_bus_load(c);
  if (!load.fits()) {
    throw std::invalid_argument("bus load too high: " + describe(c, load) + " exceeds the " +
                                std::to_string(static_cast<int>(100 * max_worst_case_load)) +
                                " % worst-case limit of classic CAN (fewer channels, a lower "
                                "sample rate, or a second bus)");
  }
}

}  // namespace rigdrive::can
