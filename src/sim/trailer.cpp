#include "rigdrive/sim/trailer.hpp"

#include "parameter_check.hpp"
#include "rk4.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rigdrive::sim {
namespace {

enum : int { xL, xR, zb, pb, za, pa, vzb, vpb, vza, vpa, state_size };

}  // namespace

struct TrailerAxle::Buffers {
  detail::Rk4Buffers rk4;
};

void validate(const TrailerParams& p) {
  const detail::ParameterCheck check("trailer");
  check.positive(p.sample_rate_hz, "sample_rate_hz");
  check.substeps(p.substeps);
  check.non_negative(p.gravity, "gravity");
  check.positive(p.body_mass, "body.mass");
  check.positive(p.body_roll_inertia, "body.roll_inertia");
  check.positive(p.axle_mass, "axle.mass");
  check.positive(p.axle_roll_inertia, "axle.roll_inertia");
  check.positive(p.track, "axle.track");
  check.positive(p.spring_track, "axle.spring_track");
  check.components(p.servo, p.tire, p.suspension);
  check.non_negative(p.suspension.bump_clearance, "suspension.bump_clearance");
  check.non_negative(p.suspension.rebound_clearance, "suspension.rebound_clearance");
  check.non_negative(p.suspension.stop_linear, "suspension.stop_linear");
  check.non_negative(p.suspension.stop_cubic, "suspension.stop_cubic");
  // RK4 is stable for |lambda h| < 2.78; keep the fastest mode (servo or wheel hop) well inside.
  const double h = 1.0 / (p.sample_rate_hz * p.substeps);
  const double servo_pole = 2 * std::numbers::pi * p.servo.bandwidth_hz;
  const double hop = std::sqrt(2 * (p.tire.stiffness + p.suspension.stiffness) / p.axle_mass);
  if (std::max(servo_pole, hop) * h > 1.0) {
    throw std::invalid_argument("trailer: " + std::to_string(p.substeps) +
                                " substeps are too few for the servo bandwidth and wheel-hop "
                                "frequency at this sample rate (raise substeps)");
  }
}

TrailerAxle::TrailerAxle(const TrailerParams& params)
    : p_(params), buffers_(std::make_unique<Buffers>()) {
  validate(p_);
  response_info_ = {{"SPINDLE_L_AZ", "m/s^2"}, {"SPINDLE_R_AZ", "m/s^2"}};
  actuator_info_ = {{"ACT_L", "m"}, {"ACT_R", "m"}};
  // Each tire carries half of body and axle at rest.
  static_deflection_ = 0.5 * (p_.body_mass + p_.axle_mass) * p_.gravity / p_.tire.stiffness;
  state_.assign(state_size, 0.0);
  buffers_->rk4.resize(state_size);
}

TrailerAxle::~TrailerAxle() = default;

void TrailerAxle::reset() {
  state_.assign(state_size, 0.0);
  target_[0] = target_[1] = 0;
  liftoff_substeps_ = 0;
  tire_liftoff_substeps_[0] = tire_liftoff_substeps_[1] = 0;
}

void TrailerAxle::derivative(const double* s, double* ds, bool count_liftoff, double* spindle_acc) {
  const bool lin = p_.linear;
  const double wheel_y[2] = {0.5 * p_.track, -0.5 * p_.track};
  const double strut_y[2] = {0.5 * p_.spring_track, -0.5 * p_.spring_track};
  double tire_f[2];
  bool all_in_contact = true;
  for (int j = 0; j < 2; ++j) {
    const double x = s[xL + j];
    const double v = servo_velocity(p_.servo, target_[j], x, lin);
    ds[xL + j] = v;
    const double wheel = s[za] + wheel_y[j] * s[pa];
    const double wheel_v = s[vza] + wheel_y[j] * s[vpa];
    bool contact = true;
    tire_f[j] = tire_force(p_.tire, static_deflection_, x - wheel, v - wheel_v, lin, contact);
    all_in_contact = all_in_contact && contact;
    if (count_liftoff && !contact) ++tire_liftoff_substeps_[j];
  }
  if (count_liftoff && !all_in_contact) ++liftoff_substeps_;
  double strut_f[2];
  for (int i = 0; i < 2; ++i) {
    const double comp = (s[za] + strut_y[i] * s[pa]) - (s[zb] + strut_y[i] * s[pb]);
    const double rate = (s[vza] + strut_y[i] * s[vpa]) - (s[vzb] + strut_y[i] * s[vpb]);
    strut_f[i] = suspension_force(p_.suspension, comp, rate, lin);
  }
  const double az_b = (strut_f[0] + strut_f[1]) / p_.body_mass;
  const double ap_b = (strut_y[0] * strut_f[0] + strut_y[1] * strut_f[1]) / p_.body_roll_inertia;
  const double az_a = (tire_f[0] + tire_f[1] - strut_f[0] - strut_f[1]) / p_.axle_mass;
  const double ap_a = (wheel_y[0] * tire_f[0] + wheel_y[1] * tire_f[1] - strut_y[0] * strut_f[0] -
                       strut_y[1] * strut_f[1]) /
                      p_.axle_roll_inertia;
  ds[zb] = s[vzb];
  ds[pb] = s[vpb];
  ds[za] = s[vza];
  ds[pa] = s[vpa];
  ds[vzb] = az_b;
  ds[vpb] = ap_b;
  ds[vza] = az_a;
  ds[vpa] = ap_a;
  if (spindle_acc != nullptr) {
    spindle_acc[0] = az_a + wheel_y[0] * ap_a;
    spindle_acc[1] = az_a + wheel_y[1] * ap_a;
  }
}

void TrailerAxle::sample(std::span<double> positions_m, std::span<double> responses) {
  // Positions and spindle accelerations now, with the target held until this instant.
  double ds[state_size];
  derivative(state_.data(), ds, false, responses.data());
  positions_m[0] = state_[xL];
  positions_m[1] = state_[xR];
}

void TrailerAxle::step(std::span<const double> setpoints_m, std::span<double> positions_m,
                       std::span<double> responses) {
  sample(positions_m, responses);
  // Latch the new setpoints and integrate one period.
  target_[0] = setpoints_m[0];
  target_[1] = setpoints_m[1];
  const double h = 1.0 / (p_.sample_rate_hz * p_.substeps);
  for (int k = 0; k < p_.substeps; ++k) {
    detail::rk4_step(state_, h, buffers_->rk4, [this](const double* s, double* d, bool first) {
      derivative(s, d, first, nullptr);
    });
  }
}

bool TrailerAxle::at_stroke_limit(int a) const {
  return std::abs(state_[xL + a]) >= p_.servo.stroke_limit;
}

double TrailerAxle::energy() const {
  const auto& s = state_;
  const double wheel_y = 0.5 * p_.track, strut_y = 0.5 * p_.spring_track;
  double e = 0.5 * p_.body_mass * s[vzb] * s[vzb] + 0.5 * p_.body_roll_inertia * s[vpb] * s[vpb] +
             0.5 * p_.axle_mass * s[vza] * s[vza] + 0.5 * p_.axle_roll_inertia * s[vpa] * s[vpa];
  for (const double sign : {1.0, -1.0}) {
    const double comp = (s[za] + sign * strut_y * s[pa]) - (s[zb] + sign * strut_y * s[pb]);
    e += 0.5 * p_.suspension.stiffness * comp * comp;
    const int j = sign > 0 ? xL : xR;
    const double rel = s[j] - (s[za] + sign * wheel_y * s[pa]);
    e += 0.5 * p_.tire.stiffness * rel * rel;
  }
  return e;
}

}  // namespace rigdrive::sim
