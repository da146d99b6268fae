#pragma once
// A time history from the file a rig engineer names: CSV by its extension, RPC III otherwise.
// The reader's warnings go to stderr under the command's name.

#include "rigdrive/signal/time_history.hpp"

#include <string>

namespace rigdrive::cli {

bool is_csv_path(const std::string& path);
signal::TimeHistory read_history_file(const std::string& command, const std::string& path);

}  // namespace rigdrive::cli
