#pragma once
// systemd notification in one small module (as Knot DNS does): READY=1, STATUS=, STOPPING=1 and
// WATCHDOG=1 through sd_notify. Outside systemd (no NOTIFY_SOCKET) every call is a no-op.

#include <chrono>
#include <string>

namespace rigdrive::daemon::systemd {

void notify_ready(const std::string& status);
void notify_status(const std::string& status);
void notify_stopping(const std::string& status);
void notify_watchdog();
// The unit's WatchdogSec (from WATCHDOG_USEC), or zero when the watchdog is off.
std::chrono::microseconds watchdog_interval();

}  // namespace rigdrive::daemon::systemd
