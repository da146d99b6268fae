// Measured on the nonlinear simulated trailer (sim/trailer.hpp: servo flow saturation, tire
// liftoff, bump stops): a road target that needs more stroke than the actuators are given. The
// clipped drive (today's practice) against the constrained drive: both within every limit, the
// constrained one closer to the target on the rig itself, not only through the linear model.

#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/limits/clip.hpp"
#include "rigdrive/limits/constrain.hpp"
#include "rigdrive/limits/forward_model.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/signal/metrics.hpp"
#include "rigdrive/sim/trailer.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace rigdrive;

TEST(NonlinearRig, ConstrainedDriveBeatsTheClippedDriveWithinEveryLimit) {
  sim::TrailerAxle rig{sim::TrailerParams{}};

  // Identify the forward model from a noise run, as a campaign does.
  signal::ExcitationSpec noise;
  noise.duration_s = 90.0;
  noise.start_level = 0.005;
  noise.end_level = 0.025;
  noise.shape = signal::ExcitationShape::FlatVelocity;
  noise.corner_hz = 5.0;
  const signal::TimeHistory noise_drive = signal::generate_excitation(noise);
  const signal::TimeHistory noise_response = sim::simulate(rig, noise_drive);
  limits::ForwardOptions fo;
  fo.max_lag = 100;
  fo.regularizer.kind = sysid::RegularizerKind::Ridge;
  fo.gamma = 1e-2;
  const limits::ForwardIdentification id = limits::identify_forward_fir(noise_drive, noise_response, fo);

  // The target: the rig's response to a rough road with bumps, 20 s.
  campaign::RoadSpec road;
  road.duration_s = 12.0;
  road.roughness_level = 0.02;
  road.bump_height = 0.03;
  road.bumps = 3;
  const signal::TimeHistory target = sim::simulate(rig, campaign::road_drive(road, 2));

  limits::ConstrainOptions o;
  o.solve.lambda = 1e-4;
  o.window_s = 6.0;
  o.overlap_s = 2.0;
  const limits::DriveSolution free = limits::solve_drive(id.model, target, o.solve);
  // The actuators get 60 % of the stroke the unconstrained drive asks for.
  const double needed = free.drive.data().cwiseAbs().maxCoeff();
  std::vector<limits::ActuatorLimits> limits;
  for (int a = 0; a < 2; ++a) {
    limits::ActuatorLimits l;
    l.name = free.drive.info(a).name;
    l.stroke_min_m = -0.6 * needed;
    l.stroke_max_m = 0.6 * needed;
    l.max_velocity_m_s = 1.0;  // the servo valves' flow (sim::ServoParams)
    l.max_acceleration_m_s2 = 150.0;
    limits.push_back(l);
  }
  ASSERT_FALSE(limits::within_limits(free.drive, limits));

  const signal::TimeHistory clipped = limits::clip_drive(free.drive, limits);
  const limits::ConstrainedDrive constrained = limits::constrain_drive(id.model, target, limits, o);
  ASSERT_TRUE(constrained.optimizer_ran);
  EXPECT_TRUE(limits::within_limits(clipped, limits));
  EXPECT_TRUE(limits::within_limits(constrained.drive, limits)) << limits::describe(constrained.use);

  const Eigen::VectorXd e_free = signal::rms_error_ratio(target, sim::simulate(rig, free.drive));
  const Eigen::VectorXd e_clip = signal::rms_error_ratio(target, sim::simulate(rig, clipped));
  const Eigen::VectorXd e_opt = signal::rms_error_ratio(target, sim::simulate(rig, constrained.drive));
  std::printf("nonlinear trailer, stroke limited to +-%.1f mm (the unconstrained drive needs +-%.1f mm)\n",
              600.0 * needed, 1000.0 * needed);
  std::printf("  response RMS error ratio per channel, played on the rig:\n");
  std::printf("    unconstrained (violates the stroke): %.3f %.3f\n", e_free[0], e_free[1]);
  std::printf("    clipped:                             %.3f %.3f\n", e_clip[0], e_clip[1]);
  std::printf("    constrained (Ipopt, %d windows, %d iterations, %.2f s): %.3f %.3f\n", constrained.windows,
              constrained.iterations, constrained.seconds, e_opt[0], e_opt[1]);
  std::printf("  limit use of the constrained drive:\n%s", limits::describe(constrained.use).c_str());
  EXPECT_LT(e_opt.mean(), e_clip.mean());
  EXPECT_LT(e_opt.maxCoeff(), e_clip.maxCoeff());
}
