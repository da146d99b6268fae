#pragma once
// The paper's example rig (Brudnak 2005): the rear axle of a single-axle trailer standing on two
// tire-coupled actuators, left and right. Displacement setpoints in [m], spindle vertical
// accelerations out [m/s^2].
//
// Degrees of freedom (from static equilibrium): body heave z_b and roll phi_b (the sprung mass the
// axle carries), rigid beam axle heave z_a and roll phi_a, and the two actuator pad positions
// x_L, x_R. The rigid axle couples left and right in roll; the nonlinear physics sit in the
// components (components.hpp): servo velocity saturation and stroke limits, tire liftoff,
// asymmetric damping, progressive bump and rebound stops. `linear = true` keeps only the
// linearization. Integration: RK4, `substeps` per sample period, setpoints held (ZOH).

#include "rigdrive/sim/components.hpp"
#include "rigdrive/sim/plant.hpp"

#include <memory>
#include <string>
#include <vector>

namespace rigdrive::sim {

struct TrailerParams {
  double sample_rate_hz = 204.8;
  int substeps = 10;
  bool linear = false;
  double gravity = 9.81;
  double body_mass = 600;           // kg, sprung mass carried by the rear axle
  double body_roll_inertia = 250;   // kg m^2 about the roll axis
  double axle_mass = 120;           // kg, beam axle with hubs, brakes, wheels
  double axle_roll_inertia = 45;    // kg m^2
  double track = 1.6;               // m between tire contact centres = actuator spacing
  double spring_track = 1.2;        // m between the left and right struts
  ServoParams servo;
  TireParams tire;
  SuspensionParams suspension;
};

// Throws std::invalid_argument naming the first parameter that is not physical.
void validate(const TrailerParams& p);

class TrailerAxle final : public Plant {
 public:
  explicit TrailerAxle(const TrailerParams& params);

  int actuators() const override { return 2; }
  int responses() const override { return 2; }
  double sample_rate() const override { return p_.sample_rate_hz; }
  const std::vector<signal::ChannelInfo>& response_channels() const override { return response_info_; }
  const std::vector<signal::ChannelInfo>& actuator_channels() const override { return actuator_info_; }
  void reset() override;
  void step(std::span<const double> setpoints_m, std::span<double> positions_m,
            std::span<double> responses) override;
  void sample(std::span<double> positions_m, std::span<double> responses) override;
  bool at_stroke_limit(int a) const override;
  long liftoff_substeps() const override { return liftoff_substeps_; }
  long tire_liftoff_substeps(int a) const override { return a >= 0 && a < 2 ? tire_liftoff_substeps_[a] : 0; }

  const TrailerParams& params() const { return p_; }
  // Static tire deflection per wheel [m]: the pad may drop this far below the wheel before the
  // tire leaves it.
  double static_tire_deflection() const { return static_deflection_; }
  // Kinetic + potential energy of the deviation from equilibrium [J] (linear springs only).
  double energy() const;

 private:
  // ds = f(s); writes spindle accelerations into `spindle_acc` when not null.
  void derivative(const double* s, double* ds, bool count_liftoff, double* spindle_acc);

  TrailerParams p_;
  std::vector<signal::ChannelInfo> response_info_;
  std::vector<signal::ChannelInfo> actuator_info_;
  double static_deflection_ = 0;
  std::vector<double> state_;  // x_L x_R z_b phi_b z_a phi_a, then the 4 rates
  double target_[2] = {0, 0};
  long liftoff_substeps_ = 0;
  long tire_liftoff_substeps_[2] = {0, 0};
  struct Buffers;
  std::unique_ptr<Buffers> buffers_;

 public:
  ~TrailerAxle() override;
};

}  // namespace rigdrive::sim
