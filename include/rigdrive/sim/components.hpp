#pragma once
// The pieces every plant model is built from, with the physics that make a rig nonlinear:
// a servo loop with flow (velocity) saturation and stroke limits, a tire that can lift off its
// pad, a suspension with asymmetric damping and progressive bump stops. Each has a `linear` mode
// that keeps only its linearization about static equilibrium (no saturation, no liftoff, no
// bump stops, the mean of rebound and compression damping), so a whole model becomes linear.
//
// Forces are deviations from the static preload (gravity is balanced at equilibrium), so a model
// at rest with zero input stays exactly at rest.

#include <algorithm>
#include <numbers>

namespace rigdrive::sim {

struct ServoParams {
  double bandwidth_hz = 30.0;    // closed-loop position bandwidth: v = 2 pi f (target - x)
  double max_velocity = 1.0;     // m/s, flow saturation of the servo valve
  double stroke_limit = 0.125;   // m, +/- from mid-stroke
};

struct TireParams {
  double stiffness = 200e3;  // N/m
  double damping = 100.0;    // N s/m
};

struct SuspensionParams {
  double stiffness = 40e3;           // N/m, main spring
  double damping_compression = 1500; // N s/m (bump)
  double damping_rebound = 4000;     // N s/m (rebound), typically 2-3x compression
  double bump_clearance = 0.05;      // m of compression from static before the bump stop
  double rebound_clearance = 0.07;   // m of extension from static before the rebound stop
  double stop_linear = 2e5;          // N/m, bump stop F = k1 e + k3 e^3
  double stop_cubic = 5e8;           // N/m^3
};

// Actuator velocity commanded by the servo loop.
inline double servo_velocity(const ServoParams& p, double target, double x, bool linear) {
  double v = 2 * std::numbers::pi * p.bandwidth_hz * (target - x);
  if (linear) return v;
  v = std::clamp(v, -p.max_velocity, p.max_velocity);
  if ((x >= p.stroke_limit && v > 0) || (x <= -p.stroke_limit && v < 0)) v = 0;
  return v;
}

// Tire force on the wheel, as a deviation from its static load k * static_deflection.
// `rel` = pad displacement minus wheel displacement (both from equilibrium), `rel_rate` its rate.
// Sets `in_contact` false when the tire has left the pad (nonlinear mode only).
inline double tire_force(const TireParams& p, double static_deflection, double rel, double rel_rate,
                         bool linear, bool& in_contact) {
  in_contact = true;
  if (linear) return p.stiffness * rel + p.damping * rel_rate;
  const double deflection = static_deflection + rel;
  if (deflection <= 0) {
    in_contact = false;
    return -p.stiffness * static_deflection;
  }
  // The pad can only push: a tire's damping cannot pull the wheel down onto it.
  const double total = std::max(0.0, p.stiffness * deflection + p.damping * rel_rate);
  return total - p.stiffness * static_deflection;
}

// Suspension force pushing body up and axle down, as a deviation from the static preload.
// `compression` = axle minus body displacement at the strut (from equilibrium), `rate` its rate.
inline double suspension_force(const SuspensionParams& p, double compression, double rate, bool linear) {
  if (linear) {
    return p.stiffness * compression + 0.5 * (p.damping_compression + p.damping_rebound) * rate;
  }
  double f = p.stiffness * compression + (rate > 0 ? p.damping_compression : p.damping_rebound) * rate;
  const double bump = compression - p.bump_clearance;
  if (bump > 0) f += p.stop_linear * bump + p.stop_cubic * bump * bump * bump;
  const double rebound = -compression - p.rebound_clearance;
  if (rebound > 0) f -= p.stop_linear * rebound + p.stop_cubic * rebound * rebound * rebound;
  return f;
}

}  // namespace rigdrive::sim
