#pragma once
// The end of `rigdrive play` said for a person: what happened, at which second of the drive, what
// the rig did, and where the record is, from the daemon's "done ..." line (daemon.cpp; its
// key=value form stays available to scripts behind --key-value).

#include <string>
#include <vector>

namespace rigdrive::cli {

// `done` is the daemon's line, `rate_hz` the drive's rate, `drive_samples` its length,
// `response_path` where the client wrote the response ("" when none came back), `warnings` the
// play's "warning ..." lines (response warnings, said after what happened).
std::string play_sentence(const std::string& done, double rate_hz, long long drive_samples,
                          const std::string& response_path, const std::vector<std::string>& warnings = {});

}  // namespace rigdrive::cli
