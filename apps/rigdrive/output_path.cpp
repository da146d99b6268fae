#include "output_path.hpp"

#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace fs = std::filesystem;

namespace rigdrive::cli {

namespace {

// The same file: by inode when both exist, else by their normal absolute paths.
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

}  // namespace

void check_output(const std::string& output, const std::vector<std::string>& inputs) {
  for (const std::string& in : inputs) {
    if (!in.empty() && same_file(output, in)) {
      throw std::invalid_argument("the output " + output + " is the input " + in +
                                  ": writing it would overwrite what it is computed from; give another -o");
    }
  }
  const fs::path dir = fs::path(output).has_parent_path() ? fs::path(output).parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw std::invalid_argument("the output " + output + " cannot be written: its directory " + dir.string() +
                                " does not exist (nothing was done)");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw std::invalid_argument("the output " + output + " cannot be written: its directory " + dir.string() +
                                " is not writable (nothing was done)");
  }
}

}  // namespace rigdrive::cli
