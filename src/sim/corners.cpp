#include "rigdrive/sim/corners.hpp"

#include "parameter_check.hpp"
#include "rk4.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace rigdrive::sim {
namespace {

// Body share of each corner's static load: the body settles on springs of equal stiffness, so
// the loads follow from force and moment balance about the centre of gravity (statically
// indeterminate for N > 3, hence the stiffness-weighted solution).
std::vector<double> static_body_loads(const CornersParams& p) {
  Eigen::Matrix3d k = Eigen::Matrix3d::Zero();
  for (const Corner& c : p.corners) {
    const Eigen::Vector3d r(1.0, c.y, c.x);
    k += r * r.transpose();
  }
  const double scale = k.trace();
  if (std::abs(k.determinant()) < 1e-9 * scale * scale * scale) {
    throw std::invalid_argument("corners: the corners lie on one line; the body would be free "
                                "to roll or pitch (give at least three corners not in a line)");
  }
  const Eigen::Vector3d q = k.ldlt().solve(Eigen::Vector3d(p.body_mass * p.gravity, 0, 0));
  std::vector<double> loads;
  for (const Corner& c : p.corners) loads.push_back(q(0) + c.y * q(1) + c.x * q(2));
  return loads;
}

}  // namespace

struct CornersVehicle::Buffers {
  detail::Rk4Buffers rk4;
};

void validate(const CornersParams& p) {
  const detail::ParameterCheck check("corners");
  check.positive(p.sample_rate_hz, "sample_rate_hz");
  check.substeps(p.substeps);
  if (p.corners.size() < 3 || p.corners.size() > 32) {
    throw std::invalid_argument("corners: need 3..32 corners, have " + std::to_string(p.corners.size()));
  }
  check.non_negative(p.gravity, "gravity");
  check.positive(p.body_mass, "body.mass");
  check.positive(p.body_roll_inertia, "body.roll_inertia");
  check.positive(p.body_pitch_inertia, "body.pitch_inertia");
  for (std::size_t i = 0; i < p.corners.size(); ++i) {
    const Corner& c = p.corners[i];
    const std::string where = "corner[" + std::to_string(i) + "] (" + c.name + ")";
    if (c.name.empty()) throw std::invalid_argument("corners: corner[" + std::to_string(i) + "] has no name");
    check.positive(c.unsprung_mass, where + ".unsprung_mass");
    if (!std::isfinite(c.x) || !std::isfinite(c.y)) throw std::invalid_argument("corners: " + where + " position is not finite");
  }
  check.components(p.servo, p.tire, p.suspension);
  const std::vector<double> loads = static_body_loads(p);
  for (std::size_t i = 0; i < loads.size(); ++i) {
    if (loads[i] <= 0) {
      throw std::invalid_argument("corners: corner " + p.corners[i].name +
                                  " would carry no static load; the centre of gravity is outside "
                                  "the corners");
    }
  }
  double lightest = p.corners[0].unsprung_mass;
  for (const Corner& c : p.corners) lightest = std::min(lightest, c.unsprung_mass);
  const double h = 1.0 / (p.sample_rate_hz * p.substeps);
  const double hop = std::sqrt((p.tire.stiffness + p.suspension.stiffness) / lightest);
  if (std::max(2 * std::numbers::pi * p.servo.bandwidth_hz, hop) * h > 1.0) {
    throw std::invalid_argument("corners: " + std::to_string(p.substeps) +
                                " substeps are too few for the servo bandwidth and wheel-hop "
                                "frequency at this sample rate (raise substeps)");
  }
}

CornersVehicle::CornersVehicle(const CornersParams& params)
    : p_(params), buffers_(std::make_unique<Buffers>()) {
  validate(p_);
  n_ = static_cast<int>(p_.corners.size());
  for (const Corner& c : p_.corners) {
    response_info_.push_back({c.name + "_SPINDLE_AZ", "m/s^2"});
    actuator_info_.push_back({"ACT_" + c.name, "m"});
  }
  for (const Corner& c : p_.corners) response_info_.push_back({c.name + "_BODY_AZ", "m/s^2"});
  const std::vector<double> body = static_body_loads(p_);
  for (int i = 0; i < n_; ++i) {
    static_load_.push_back(body[i] + p_.corners[i].unsprung_mass * p_.gravity);
    static_deflection_.push_back(static_load_.back() / p_.tire.stiffness);
  }
  // State: N actuators | body z, roll, pitch | N wheels | body rates | N wheel rates.
  state_.assign(6 + 3 * n_, 0.0);
  target_.assign(n_, 0.0);
  strut_force_.assign(n_, 0.0);
  tire_liftoff_substeps_.assign(static_cast<std::size_t>(n_), 0);
  scratch_ds_.assign(state_.size(), 0.0);
  buffers_->rk4.resize(state_.size());
}

CornersVehicle::~CornersVehicle() = default;

void CornersVehicle::reset() {
  std::fill(state_.begin(), state_.end(), 0.0);
  std::fill(target_.begin(), target_.end(), 0.0);
  liftoff_substeps_ = 0;
  tire_liftoff_substeps_.assign(static_cast<std::size_t>(n_), 0);
}

void CornersVehicle::derivative(const double* s, double* ds, bool count_liftoff, double* responses) {
  const bool lin = p_.linear;
  const int n = n_;
  const int body = n, wheel = n + 3, body_v = 2 * n + 3, wheel_v = 2 * n + 6;
  double fz = 0, mroll = 0, mpitch = 0;
  bool all_in_contact = true;
  for (int i = 0; i < n; ++i) {
    const Corner& c = p_.corners[i];
    const double x = s[i];
    const double v = servo_velocity(p_.servo, target_[i], x, lin);
    ds[i] = v;
    const double zw = s[wheel + i], vw = s[wheel_v + i];
    bool contact = true;
    const double ft = tire_force(p_.tire, static_deflection_[i], x - zw, v - vw, lin, contact);
    all_in_contact = all_in_contact && contact;
    if (count_liftoff && !contact) ++tire_liftoff_substeps_[static_cast<std::size_t>(i)];
    // Body point above the corner: heave + y roll + x pitch (pitch positive nose up).
    const double zb = s[body] + c.y * s[body + 1] + c.x * s[body + 2];
    const double vb = s[body_v] + c.y * s[body_v + 1] + c.x * s[body_v + 2];
    const double fs = suspension_force(p_.suspension, zw - zb, vw - vb, lin);
    strut_force_[i] = fs;
    fz += fs;
    mroll += c.y * fs;
    mpitch += c.x * fs;
    ds[wheel + i] = vw;
    ds[wheel_v + i] = (ft - fs) / c.unsprung_mass;
  }
  if (count_liftoff && !all_in_contact) ++liftoff_substeps_;
  const double az = fz / p_.body_mass, ar = mroll / p_.body_roll_inertia, ap = mpitch / p_.body_pitch_inertia;
  for (int k = 0; k < 3; ++k) ds[body + k] = s[body_v + k];
  ds[body_v] = az;
  ds[body_v + 1] = ar;
  ds[body_v + 2] = ap;
  if (responses != nullptr) {
    for (int i = 0; i < n; ++i) {
      responses[i] = ds[wheel_v + i];
      responses[n + i] = az + p_.corners[i].y * ar + p_.corners[i].x * ap;
    }
  }
}

void CornersVehicle::sample(std::span<double> positions_m, std::span<double> responses) {
  derivative(state_.data(), scratch_ds_.data(), false, responses.data());
  for (int i = 0; i < n_; ++i) positions_m[i] = state_[i];
}

void CornersVehicle::step(std::span<const double> setpoints_m, std::span<double> positions_m,
                          std::span<double> responses) {
  sample(positions_m, responses);
  for (int i = 0; i < n_; ++i) target_[i] = setpoints_m[i];
  const double h = 1.0 / (p_.sample_rate_hz * p_.substeps);
  for (int k = 0; k < p_.substeps; ++k) {
    detail::rk4_step(state_, h, buffers_->rk4, [this](const double* s, double* d, bool first) {
      derivative(s, d, first, nullptr);
    });
  }
}

bool CornersVehicle::at_stroke_limit(int a) const {
  return std::abs(state_[a]) >= p_.servo.stroke_limit;
}

}  // namespace rigdrive::sim
