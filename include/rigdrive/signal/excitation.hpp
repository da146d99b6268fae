#pragma once
// Band-limited random noise drives for system identification (paper: EXAMPLE, Figures 11-12).
//
// The drive is specified in the frequency domain, as rig engineers do: a displacement PSD shape
// inside [f_low, f_high], nothing outside. Each channel gets its own random phases (so channels
// are uncorrelated), the record is scaled to unit RMS, multiplied by an amplitude envelope that
// rises linearly from `start_level` to `end_level` (so the rig sees every energy level from mild
// to severe: the paper's +-0.5 cm rising to +-2.5 cm), and its ends are tapered so it starts and
// stops at rest.
//
// Levels are "peak" amplitudes in the Gaussian sense: level = 3 x local RMS, so +-level holds
// 99.7 % of the samples. A shape flat in velocity or acceleration above a corner frequency keeps
// high-frequency content (and so actuator velocity and acceleration) down.

#include "rigdrive/signal/time_history.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace rigdrive::signal {

enum class ExcitationShape {
  FlatDisplacement,  // displacement PSD flat over the band
  FlatVelocity,      // flat displacement below the corner, flat velocity (PSD ~ 1/f^2) above it
  FlatAcceleration,  // flat displacement below the corner, flat acceleration (PSD ~ 1/f^4) above it
  UserPsd,           // the table `user_psd`, log-log interpolated, inside the band
};

struct ExcitationSpec {
  Eigen::Index channels = 2;
  double sample_rate_hz = 204.8;
  double duration_s = 300.0;
  double f_low_hz = 0.5;
  double f_high_hz = 50.0;
  ExcitationShape shape = ExcitationShape::FlatDisplacement;
  double corner_hz = 5.0;  // for FlatVelocity / FlatAcceleration
  std::vector<std::pair<double, double>> user_psd;  // (f [Hz], relative PSD), f increasing
  double start_level = 0.005;  // +-3 sigma at the start [unit]
  double end_level = 0.025;    // +-3 sigma at the end [unit]
  double taper_s = 2.0;        // raised-cosine taper at each end
  std::uint64_t seed = 1;
  std::string unit = "m";
  std::vector<std::string> names;  // empty: DRIVE1..DRIVEn
};

// Checks the spec and says what is wrong (throws std::invalid_argument).
void validate(const ExcitationSpec& spec);

// The relative displacement PSD the spec asks for at frequency f (0 outside the band).
double excitation_shape(const ExcitationSpec& spec, double f_hz);

// The noise drive (samples x channels). Same spec and seed give the same samples bit for bit on
// any platform: phases come from the raw 64-bit Mersenne Twister stream, not a library distribution.
TimeHistory generate_excitation(const ExcitationSpec& spec);

ExcitationShape parse_excitation_shape(const std::string& name);  // displacement|velocity|acceleration|psd
std::string to_string(ExcitationShape shape);

// Reads a user PSD table: two numbers per line (frequency Hz, PSD), '#' comments, comma or space
// separated. Errors name the file and line.
std::vector<std::pair<double, double>> read_psd_table(const std::string& path);

}  // namespace rigdrive::signal
