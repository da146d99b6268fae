#include "rigdrive/io/csv.hpp"

#include "number_text.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/file_error.hpp"
#include "rigdrive/io/quoted.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace rigdrive::io {
namespace {

using detail::format_double;
using detail::parse_double;
using detail::trim;

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// "LF_Z [m]" -> {"LF_Z", "m"}; "LF_Z" -> {"LF_Z", ""}.
signal::ChannelInfo split_name_unit(std::string_view field) {
  if (!field.empty() && field.back() == ']') {
    const std::size_t open = field.rfind('[');
    if (open != std::string_view::npos) {
      return {std::string(trim(field.substr(0, open))), std::string(trim(field.substr(open + 1, field.size() - open - 2)))};
    }
  }
  return {std::string(field), ""};
}

// Seconds per unit of a time column header, or 0 if the column is not a time column.
double time_column_factor(std::string_view field) {
  const signal::ChannelInfo h = split_name_unit(field);
  const std::string name = lower(h.name);
  const std::string unit = lower(h.unit);
  if (name == "time_s" && unit.empty()) return 1.0;
  if (name == "time_ms" && unit.empty()) return 1e-3;
  if (name == "time" || name == "t") {
    if (unit.empty() || unit == "s") return 1.0;
    if (unit == "ms") return 1e-3;
  }
  return 0.0;
}

// `line` 0: a problem of the whole file rather than of one line.
[[noreturn]] void csv_fail(const std::string& name, long long line, const std::string& problem) {
  throw FileError(name, (line > 0 ? "line " + std::to_string(line) + ": " : std::string()) + problem);
}

}  // namespace

signal::TimeHistory parse_csv(std::string_view text, const std::string& name, const CsvReadOptions& options) {
  const auto fail = [&](long long line, const std::string& problem) { csv_fail(name, line, problem); };
  std::vector<signal::ChannelInfo> infos;
  double time_factor = 0.0;
  std::size_t fields_per_row = 0;
  std::vector<double> values;  // row-major while reading
  std::vector<double> times;
  std::vector<long long> time_lines;
  long long line_no = 0;
  std::size_t pos = 0;
  bool have_header = false;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view raw = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    const auto fields = split_fields(line);
    if (!have_header) {
      have_header = true;
      time_factor = time_column_factor(fields[0]);
      fields_per_row = fields.size();
      for (std::size_t i = time_factor > 0.0 ? 1 : 0; i < fields.size(); ++i) {
        if (fields[i].empty()) fail(line_no, "column " + std::to_string(i + 1) + " has an empty name");
        infos.push_back(split_name_unit(fields[i]));
      }
      if (infos.empty()) fail(line_no, "the header names no channel columns");
      continue;
    }
    if (fields.size() != fields_per_row) {
      fail(line_no, std::to_string(fields.size()) + " fields, the header has " + std::to_string(fields_per_row) +
                        " (ragged row)");
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const auto v = parse_double(fields[i]);
      if (!v || !std::isfinite(*v)) {
        const std::string column = time_factor > 0.0 && i == 0 ? "time" : infos[i - (time_factor > 0.0 ? 1 : 0)].name;
        fail(line_no, "column " + std::to_string(i + 1) + " (" + quoted_bytes(column) + "): " + quoted_bytes(fields[i]) +
                          " is not a finite number");
      }
      if (time_factor > 0.0 && i == 0) {
        times.push_back(*v * time_factor);
        time_lines.push_back(line_no);
      } else {
        values.push_back(*v);
      }
    }
  }
  if (!have_header) fail(0, "empty file: no header row");
  const std::size_t channels = infos.size();
  const std::size_t rows = values.size() / channels;
  if (rows == 0) fail(0, "no data rows after the header");

  double rate = 0.0;
  if (options.sample_rate_hz) {
    rate = *options.sample_rate_hz;
    if (!(rate > 0.0) || !std::isfinite(rate)) fail(0, "the given sample rate is not positive");
  } else if (time_factor > 0.0) {
    if (rows < 2) fail(0, "one row cannot give a sample rate from the time column; give the rate");
    const double dt = (times.back() - times.front()) / static_cast<double>(rows - 1);
    if (!(dt > 0.0)) fail(time_lines.back(), "the time column does not increase");
    for (std::size_t i = 0; i < rows; ++i) {
      const double expected = times.front() + static_cast<double>(i) * dt;
      // A tenth of a step: spreadsheet rounding passes, a missing or doubled row does not.
      if (std::fabs(times[i] - expected) > 0.1 * dt) {
        fail(time_lines[i], "column 1 (time): " + format_double(times[i]) + " s is not on the uniform grid of " +
                                format_double(dt) + " s steps (expected " + format_double(expected) + ")");
      }
    }
    rate = 1.0 / dt;
  } else {
    fail(0, "no time column (time_s) and no sample rate given");
  }

  Eigen::MatrixXd data(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(channels));
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < channels; ++c) {
      data(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = values[r * channels + c];
    }
  }
  return signal::TimeHistory(std::move(infos), rate, std::move(data));
}

signal::TimeHistory read_csv(const std::string& path, const CsvReadOptions& options) {
  return parse_csv(read_file_bytes(path), path, options);
}

std::string format_csv(const signal::TimeHistory& th) {
  std::string out = "time_s";
  for (Eigen::Index c = 0; c < th.channels(); ++c) {
    const auto& info = th.info(c);
    for (const std::string* s : {&info.name, &info.unit}) {
      if (s->find_first_of(",\n\r") != std::string::npos) {
        throw std::invalid_argument("format_csv: channel " + std::to_string(c + 1) + " name or unit '" + *s +
                                    "' contains a comma or line break");
      }
    }
    out += ",";
    out += info.name;
    if (!info.unit.empty()) out += " [" + info.unit + "]";
  }
  out += "\n";
  for (Eigen::Index i = 0; i < th.samples(); ++i) {
    out += format_double(static_cast<double>(i) / th.sample_rate());
    for (Eigen::Index c = 0; c < th.channels(); ++c) {
      out += ",";
      out += format_double(th(i, c));
    }
    out += "\n";
  }
  return out;
}

void write_csv(const std::string& path, const signal::TimeHistory& history) {
  const std::string text = format_csv(history);
  write_file_atomically(path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

}  // namespace rigdrive::io
