#pragma once
// `rigdrive status` said for a person, from the daemon's status line (daemon.cpp; the key=value
// form stays available to scripts behind --key-value): what the rig is doing, what happened since
// the daemon started, the latched fault in words, and how the real-time loop keeps time.

#include <string>

namespace rigdrive::cli {

// `status` is the daemon's "status state=... " line; a line of another kind is returned as it is.
std::string status_sentence(const std::string& status);

}  // namespace rigdrive::cli
