#pragma once
// A configurable N-corner vehicle (for example a 4-poster: four wheels on four actuators) to
// exercise rigs larger than the trailer. A rigid body (heave, roll, pitch about its centre of
// gravity) on N independent corners; each corner is a wheel (unsprung mass) on a suspension strut
// and a tire standing on its actuator, with the same nonlinear components as the trailer.
//
// Responses, 2N channels: the spindle vertical acceleration of every corner, then the body's
// vertical acceleration above every corner [m/s^2]. Corner positions are relative to the centre
// of gravity (x forward, y left) and must not all lie on one line.

#include "rigdrive/sim/components.hpp"
#include "rigdrive/sim/plant.hpp"

#include <memory>
#include <string>
#include <vector>

namespace rigdrive::sim {

struct Corner {
  std::string name;            // e.g. "LF"
  double x = 0;                // m forward of the centre of gravity
  double y = 0;                // m left of the centre of gravity
  double unsprung_mass = 45;   // kg
};

struct CornersParams {
  double sample_rate_hz = 204.8;
  int substeps = 10;
  bool linear = false;
  double gravity = 9.81;
  double body_mass = 1400;            // kg
  double body_roll_inertia = 500;     // kg m^2
  double body_pitch_inertia = 2000;   // kg m^2
  std::vector<Corner> corners = {{"LF", 1.3, 0.78, 45}, {"RF", 1.3, -0.78, 45},
                                 {"LR", -1.4, 0.78, 40}, {"RR", -1.4, -0.78, 40}};
  ServoParams servo;
  TireParams tire{250e3, 150};
  SuspensionParams suspension{30e3, 1800, 4500, 0.06, 0.08, 3e5, 8e8};
};

// Throws std::invalid_argument naming the first bad parameter (also corners on one line, or a
// centre of gravity outside them so that a corner would carry negative load).
void validate(const CornersParams& p);

class CornersVehicle final : public Plant {
 public:
  explicit CornersVehicle(const CornersParams& params);
  ~CornersVehicle() override;

  int actuators() const override { return n_; }
  int responses() const override { return 2 * n_; }
  double sample_rate() const override { return p_.sample_rate_hz; }
  const std::vector<signal::ChannelInfo>& response_channels() const override { return response_info_; }
  const std::vector<signal::ChannelInfo>& actuator_channels() const override { return actuator_info_; }
  void reset() override;
  void step(std::span<const double> setpoints_m, std::span<double> positions_m,
            std::span<double> responses) override;
  void sample(std::span<double> positions_m, std::span<double> responses) override;
  bool at_stroke_limit(int a) const override;
  long liftoff_substeps() const override { return liftoff_substeps_; }
  long tire_liftoff_substeps(int a) const override { return a >= 0 && a < n_ ? tire_liftoff_substeps_[static_cast<std::size_t>(a)] : 0; }

  const CornersParams& params() const { return p_; }
  // Static load on each tire [N] (body share from the static equilibrium plus the wheel).
  const std::vector<double>& static_tire_loads() const { return static_load_; }

 private:
  void derivative(const double* s, double* ds, bool count_liftoff, double* responses);

  CornersParams p_;
  int n_ = 0;
  std::vector<signal::ChannelInfo> response_info_;
  std::vector<signal::ChannelInfo> actuator_info_;
  std::vector<double> static_load_;
  std::vector<double> static_deflection_;
  std::vector<double> state_;
  std::vector<double> target_;
  std::vector<double> strut_force_;  // scratch, one per corner
  std::vector<double> scratch_ds_;
  long liftoff_substeps_ = 0;
  std::vector<long> tire_liftoff_substeps_;
  struct Buffers;
  std::unique_ptr<Buffers> buffers_;
};

}  // namespace rigdrive::sim
