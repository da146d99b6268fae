#include "rigdrive/can/bus.hpp"

namespace rigdrive::can {

std::string_view to_string(IoResult r) noexcept {
  switch (r) {
    case IoResult::ok: return "ok";
    case IoResult::timeout: return "timeout";
    case IoResult::bus_down: return "bus down";
    case IoResult::error: return "error";
  }
  return "unknown";
}

std::string_view to_string(BusState s) noexcept {
  switch (s) {
    case BusState::active: return "error-active";
    case BusState::error_warning: return "error-warning";
    case BusState::error_passive: return "error-passive";
    case BusState::bus_off: return "bus-off";
    case BusState::down: return "down";
  }
  return "unknown";
}

}  // namespace rigdrive::can
