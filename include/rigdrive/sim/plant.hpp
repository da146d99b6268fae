#pragma once
// A simulated rig: actuators driven by displacement setpoints, response channels measured on the
// specimen. Pure C++ with no CAN, so the same model runs in-process (offline campaigns, tests)
// and behind the protocol nodes of rigdrive-sim.
//
// Timing follows PROTOCOL.md exactly: at SYNC(t) the nodes sample (positions and responses), and
// only then latch COMMAND(t) as the target until SYNC(t+1). So step(setpoints of tick t) first
// reports the state at t and then integrates one sample period with those setpoints held: the
// response at tick t depends on the commands of ticks up to t-1.
//
// step() is real-time safe (no allocation): the nodes call it once per SYNC.

#include "rigdrive/signal/time_history.hpp"

#include <span>
#include <string>
#include <vector>

namespace rigdrive::sim {

class Plant {
 public:
  virtual ~Plant() = default;
  Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  virtual int actuators() const = 0;
  virtual int responses() const = 0;
  virtual double sample_rate() const = 0;
  // Name and unit of each response channel ("m/s^2" for spindle accelerations).
  virtual const std::vector<signal::ChannelInfo>& response_channels() const = 0;
  virtual const std::vector<signal::ChannelInfo>& actuator_channels() const = 0;

  // Back to static equilibrium with every actuator at 0 m.
  virtual void reset() = 0;

  // Writes the actuator positions [m] and responses measured now, then advances one sample
  // period with `setpoints_m` held. Spans must have actuators() and responses() elements.
  // Equivalent to sample() followed by the advance.
  virtual void step(std::span<const double> setpoints_m, std::span<double> positions_m,
                    std::span<double> responses) = 0;

  // Writes the actuator positions and responses measured now, with the last setpoints still
  // held, and changes nothing: what step() would report first (an FMU's outputs between steps).
  virtual void sample(std::span<double> positions_m, std::span<double> responses) = 0;

  // Actuator `a` (0-based) is at its stroke limit now.
  virtual bool at_stroke_limit(int a) const = 0;
  // Substeps so far in which at least one tire had left its pad (0 for a linear plant).
  virtual long liftoff_substeps() const = 0;
  // Substeps so far in which the tire on actuator `a`'s pad had left it (0 for a plant without
  // tires): where in a record each tire flies, for diagnostics.
  virtual long tire_liftoff_substeps(int /*a*/) const { return 0; }
};

// Offline run of a whole drive (samples x actuators, in m): returns the responses
// (samples x responses) with the plant's channel names, sampled as the nodes would. The drive's
// rate must equal the plant's. Resets the plant first.
signal::TimeHistory simulate(Plant& plant, const signal::TimeHistory& drive);

}  // namespace rigdrive::sim
