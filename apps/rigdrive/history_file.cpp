#include "history_file.hpp"

#include "rigdrive/io/csv.hpp"
#include "rigdrive/io/rpc3.hpp"

#include <iostream>

namespace rigdrive::cli {

bool is_csv_path(const std::string& path) {
  return path.size() >= 4 && (path.compare(path.size() - 4, 4, ".csv") == 0 || path.compare(path.size() - 4, 4, ".CSV") == 0);
}

signal::TimeHistory read_history_file(const std::string& command, const std::string& path) {
  if (is_csv_path(path)) return io::read_csv(path);
  auto file = io::read_rpc3(path);
  for (const auto& w : file.warnings) std::cerr << "rigdrive " << command << ": warning: " << path << ": " << w << "\n";
  return std::move(file.history);
}

}  // namespace rigdrive::cli
