#pragma once
// Time histories as CSV, for people who live in spreadsheets.
//
//   time_s,LF_Z [m],RF_Z [m]
//   0,0.0012,-0.0003
//   0.0048828125,0.0013,-0.0002
//
// One header row: an optional time column first (time_s, time, t, "time [s]" or "time [ms]"),
// then one column per channel named "NAME [unit]" (or just NAME). Comma separated, one sample a
// row, blank lines and lines starting with '#' ignored. The sample rate comes from the time
// column (which must be uniform to a tenth of a step) or is given; given wins.

#include "rigdrive/signal/time_history.hpp"

#include <optional>
#include <string>
#include <string_view>

namespace rigdrive::io {

struct CsvReadOptions {
  std::optional<double> sample_rate_hz;  // required when the file has no time column
};

// Reads a CSV time history. Throws FileError naming the file, line and column of malformed
// numbers, ragged rows, a non-uniform time column or a missing rate.
signal::TimeHistory read_csv(const std::string& path, const CsvReadOptions& options = {});
signal::TimeHistory parse_csv(std::string_view text, const std::string& name, const CsvReadOptions& options = {});

// The CSV text (time column time_s, every value in shortest round-trip form, so reading it back
// gives exactly the same numbers). Throws std::invalid_argument for names containing a comma
// or a line break.
std::string format_csv(const signal::TimeHistory& history);
// Writes format_csv(history) atomically.
void write_csv(const std::string& path, const signal::TimeHistory& history);

}  // namespace rigdrive::io
