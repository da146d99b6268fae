#pragma once
// The header records both RPC III writers build (rpc3_writer.cpp, the whole file at once;
// rpc3_stream_writer.cpp, a recording as it grows): one list of the keys a writer owns, one size
// check per record, one count of the header blocks, one placement of the records in the file's
// first blocks. Which records each writes stays with the writer (only the integer format has
// INT_FULL_SCALE, only a stream RIGDRIVE_PARTIAL). Private to io/.

#include "rigdrive/io/rpc3_header.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rigdrive::io::rpc3 {

// The keys a writer sets itself, the standard records and the per-channel ones; records passed in
// by the caller never replace them.
bool is_writer_key(std::string_view key);

// Appends key = value. Throws std::invalid_argument("<who>: header key ...") when the key or the
// value does not fit its field.
void add_record(std::vector<Rpc3Record>& records, std::string_view who, std::string key, std::string value);

// Fills in NUM_HEADER_BLOCKS and NUM_PARAMS (records 1 and 2, which every writer adds second and
// third) from the record count; returns the header's size in bytes, whole blocks.
std::size_t finish_header(std::vector<Rpc3Record>& records);

// Writes the records into `out`, which holds the header's bytes and is zeroed: one 128-byte slot
// each, the key, then the value at byte 32.
void store_records(const std::vector<Rpc3Record>& records, std::uint8_t* out);

// The DATE record of a file written now: UTC, "15:59:00 18-Dec-2026" as MTS writes it.
std::string date_now();

// Multi-word descriptions go in double quotes (MTS); the reader strips them again.
std::string quoted_if_spaced(const std::string& s);

}  // namespace rigdrive::io::rpc3
