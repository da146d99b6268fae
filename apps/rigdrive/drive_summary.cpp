#include "drive_summary.hpp"

#include "rigdrive/signal/metrics.hpp"

#include <cstdio>
#include <string>

namespace rigdrive::cli {

void print_drive_summary(std::ostream& out, const signal::TimeHistory& drive) {
  char line[256];
  std::snprintf(line, sizeof line, "%lld channels x %lld samples at %g Hz (%.1f s)\n",
                static_cast<long long>(drive.channels()), static_cast<long long>(drive.samples()),
                drive.sample_rate(), drive.duration());
  out << line;
  std::snprintf(line, sizeof line, "%-16s %-8s %12s %12s %12s %12s\n", "channel", "unit", "rms", "peak",
                "peak vel/s", "peak acc/s2");
  out << line;
  const Eigen::VectorXd r = signal::rms(drive);
  const double fs = drive.sample_rate();
  for (Eigen::Index c = 0; c < drive.channels(); ++c) {
    const auto x = drive.channel(c);
    double peak = 0.0, vel = 0.0, acc = 0.0;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      peak = std::max(peak, std::abs(x[i]));
      if (i > 0 && i + 1 < x.size()) {
        vel = std::max(vel, std::abs(x[i + 1] - x[i - 1]) * fs / 2.0);
        acc = std::max(acc, std::abs(x[i + 1] - 2.0 * x[i] + x[i - 1]) * fs * fs);
      }
    }
    std::snprintf(line, sizeof line, "%-16s %-8s %12.5g %12.5g %12.5g %12.5g\n", drive.info(c).name.c_str(),
                  drive.info(c).unit.c_str(), r[c], peak, vel, acc);
    out << line;
  }
}

}  // namespace rigdrive::cli
