#include "rigdrive/daemon/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdint>

namespace rigdrive::daemon::systemd {

namespace {
// STATUS= is one line; newlines would end the assignment early.
std::string one_line(std::string s) {
  for (char& c : s) {
    if (c == '\n') c = ' ';
  }
  return s;
}
}  // namespace

void notify_ready(const std::string& status) { sd_notify(0, ("READY=1\nSTATUS=" + one_line(status)).c_str()); }
void notify_status(const std::string& status) { sd_notify(0, ("STATUS=" + one_line(status)).c_str()); }
void notify_stopping(const std::string& status) { sd_notify(0, ("STOPPING=1\nSTATUS=" + one_line(status)).c_str()); }
void notify_watchdog() { sd_notify(0, "WATCHDOG=1"); }

std::chrono::microseconds watchdog_interval() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) return std::chrono::microseconds(static_cast<long long>(usec));
  return std::chrono::microseconds(0);
}

}  // namespace rigdrive::daemon::systemd
