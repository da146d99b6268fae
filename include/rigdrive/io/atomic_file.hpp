#pragma once
// Atomic file replacement: the bytes go to a temporary file in the same directory, are flushed
// to disk, and the temporary is renamed over the target. A crash or a full disk therefore
// leaves either the old file or the complete new one, never half a drive file that a rig
// could play.

#include <cstdint>
#include <span>
#include <string>

namespace rigdrive::io {

// Writes `bytes` to `path` atomically (temp file + fsync + rename). Throws FileError naming the
// path and the failing step (create, write, sync, rename) with the system's reason.
void write_file_atomically(const std::string& path, std::span<const std::uint8_t> bytes);

// Reads the whole file. Throws FileError if it cannot be opened or read, or is not a regular file
// (a FIFO is refused, not waited on).
std::string read_file_bytes(const std::string& path);

// Throws FileError when `path` exists and is not a regular file (a FIFO, whose open would wait for
// a writer forever, a directory, a device): what every reader of an input file calls first.
// A missing path passes, for the reader's own "cannot open" message.
void require_regular_file(const std::string& path);

}  // namespace rigdrive::io
