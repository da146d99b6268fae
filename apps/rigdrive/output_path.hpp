#pragma once
// An output a command will write, checked before the work: an output that is one of the
// command's inputs would be overwritten by its own result (`sysid -o DRIVE`), and an output in a
// directory that does not exist would fail only after the work (for `play`, after the rig has
// played). Both are refused at once, naming the paths.

#include <string>
#include <vector>

namespace rigdrive::cli {

// Throws std::invalid_argument when `output` is one of `inputs` (the same file, however named) or
// its directory does not exist or cannot be written. Empty inputs are skipped.
void check_output(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace rigdrive::cli
