// RPC III reader. The layout is described in rpc3.hpp. Every number the header claims is checked
// against the bytes actually present before anything is allocated: a corrupt or hostile file
// gives a FileError, never a crash or a huge allocation (fuzz/fuzz_rpc3_reader.cpp holds us to it).

#include "rigdrive/io/rpc3.hpp"

#include "number_text.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/file_error.hpp"
#include "rigdrive/io/quoted.hpp"
#include "rpc3_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace rigdrive::io {
namespace {

using detail::last_digit_unit;
using detail::parse_double;
using detail::parse_integer;
using detail::trim;

// Text of a fixed-width, NUL-padded field: up to the first NUL (C string), trailing blanks off.
std::string field_text(const std::uint8_t* p, std::size_t width) {
  std::size_t n = 0;
  while (n < width && p[n] != 0) ++n;
  std::string s(reinterpret_cast<const char*>(p), n);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n')) s.pop_back();
  return s;
}

// a * b, or nullopt when it leaves [0, 2^62] (all our counts are non-negative).
std::optional<std::uint64_t> mul(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r) || r > (std::uint64_t{1} << 62)) return std::nullopt;
  return r;
}

class Reader {
 public:
  Reader(std::span<const std::uint8_t> bytes, const std::string& name) : bytes_(bytes), name_(name) {}

  Rpc3File read() {
    read_header();
    interpret_header();
    read_data();
    return std::move(file_);
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const { throw FileError(name_, problem); }

  std::string where(std::size_t record) const {
    return "record " + std::to_string(record) + " at byte offset " + std::to_string(record * rpc3::kRecordBytes);
  }

  Rpc3Record record_at(std::size_t index) const {
    const std::uint8_t* p = bytes_.data() + index * rpc3::kRecordBytes;
    return {field_text(p, rpc3::kKeyBytes), field_text(p + rpc3::kKeyBytes, rpc3::kValueBytes)};
  }

  // One of the three position-fixed records at the start of every RPC III header.
  Rpc3Record fixed_record(std::size_t index, const char* expected_key) const {
    Rpc3Record r = record_at(index);
    if (r.key != expected_key) {
      fail(std::string("not an RPC III file: ") + where(index) + " must be " + expected_key + ", found key " +
           quoted_bytes(r.key));
    }
    return r;
  }

  long long fixed_integer(std::size_t index, const Rpc3Record& r, long long lo, long long hi) const {
    const auto v = parse_integer(r.value);
    if (!v) fail("key " + quoted_bytes(r.key) + " (" + where(index) + "): value " + quoted_bytes(r.value) + " is not an integer");
    if (*v < lo || *v > hi) {
      fail("key " + quoted_bytes(r.key) + " (" + where(index) + "): value " + std::to_string(*v) + " is outside [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return *v;
  }

  void read_header() {
    if (bytes_.size() < 3 * rpc3::kRecordBytes) {
      fail("truncated: " + std::to_string(bytes_.size()) +
           " bytes, an RPC III header needs at least one 512-byte block");
    }
    const Rpc3Record format = fixed_record(0, "FORMAT");
    const Rpc3Record blocks = fixed_record(1, "NUM_HEADER_BLOCKS");
    const Rpc3Record params = fixed_record(2, "NUM_PARAMS");
    // Any block count is bounded by the file itself.
    const long long max_blocks = static_cast<long long>(bytes_.size() / rpc3::kBlockBytes);
    const long long num_blocks = fixed_integer(1, blocks, 1, std::numeric_limits<long long>::max());
    if (num_blocks > max_blocks) {
      fail("truncated header: NUM_HEADER_BLOCKS=" + std::to_string(num_blocks) +
           " blocks of 512 bytes, the file has " + std::to_string(bytes_.size()) + " bytes (" +
           std::to_string(max_blocks) + " whole blocks)");
    }
    const long long num_params = fixed_integer(2, params, 3, num_blocks * rpc3::kRecordsPerBlock);
    file_.layout.header_blocks = num_blocks;
    file_.layout.format = std::string(trim(format.value));
    for (long long i = 0; i < num_params; ++i) {
      const auto index = static_cast<std::size_t>(i);
      Rpc3Record r = record_at(index);
      // Empty records inside NUM_PARAMS are padding some writers leave; they carry nothing.
      if (r.key.empty()) continue;
      record_of_.push_back(index);
      file_.header.append(std::move(r.key), std::move(r.value));
    }
    refuse_repeated_layout_keys();
  }

  // A key the reader interprets must be there once: with two CHANNELS records, which one the
  // writer meant is a guess, and a wrong guess reads the data wrong. Vendor keys may repeat.
  void refuse_repeated_layout_keys() const {
    static constexpr std::string_view interpreted[] = {
        "FORMAT", "NUM_HEADER_BLOCKS", "NUM_PARAMS", "FILE_TYPE", "TIME_TYPE", "DELTA_T", "CHANNELS", "PTS_PER_FRAME",
        "PTS_PER_GROUP", "FRAMES", "DATA_TYPE", "INT_FULL_SCALE", "SAMPLES"};
    static constexpr std::string_view per_channel[] = {"SCALE.CHAN_", "DESC.CHAN_", "UNITS.CHAN_"};
    const auto& recs = file_.header.records();
    std::unordered_map<std::string_view, std::size_t> seen;  // key -> its first record
    for (std::size_t j = 0; j < recs.size(); ++j) {
      const std::string_view key = recs[j].key;
      bool ours = false;
      for (const std::string_view k : interpreted) ours = ours || key == k;
      for (const std::string_view k : per_channel) ours = ours || key.substr(0, k.size()) == k;
      if (!ours) continue;
      const auto [first, fresh] = seen.emplace(key, j);
      if (!fresh) {
        const std::size_t i = first->second;
        fail("key " + quoted_bytes(key) + " appears twice, " + where(record_of_[i]) + " (" + quoted_bytes(recs[i].value) + ") and " +
             where(record_of_[j]) + " (" + quoted_bytes(recs[j].value) + "): which one the writer meant is a guess");
      }
    }
  }

  // The record index of the first record with this key, for error messages.
  std::size_t record_index(std::string_view key) const {
    const auto& recs = file_.header.records();
    for (std::size_t i = 0; i < recs.size(); ++i) {
      if (recs[i].key == key) return record_of_[i];
    }
    return 0;
  }

  long long required_integer(const std::string& key, long long lo, long long hi) const {
    const auto value = file_.header.get(key);
    if (!value) fail("required key " + key + " is missing from the header");
    const auto v = parse_integer(*value);
    if (!v) fail("key " + key + " (" + where(record_index(key)) + "): value " + quoted_bytes(*value) + " is not an integer");
    if (*v < lo || *v > hi) {
      fail("key " + key + " (" + where(record_index(key)) + "): value " + std::to_string(*v) + " is outside [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return *v;
  }

  // A per-channel number; `fallback` when absent, an error when present but not a number.
  double channel_number(const std::string& key, double fallback) const {
    const auto value = file_.header.get(key);
    if (!value) return fallback;
    const auto v = parse_double(*value);
    if (!v || !std::isfinite(*v)) {
      fail("key " + key + " (" + where(record_index(key)) + "): value " + quoted_bytes(*value) + " is not a finite number");
    }
    return *v;
  }

  void interpret_header() {
    Rpc3Layout& L = file_.layout;
    const std::string& fmt = L.format;
    if (fmt == "BINARY" || fmt == "BINARY_IEEE_LITTLE_END") {
      L.endian = Rpc3Endian::Little;
    } else if (fmt == "BINARY_IEEE_BIG_END") {
      L.endian = Rpc3Endian::Big;
    } else if (fmt == "ASCII") {
      fail("FORMAT=ASCII (record 0) is not supported; only BINARY, BINARY_IEEE_LITTLE_END, BINARY_IEEE_BIG_END");
    } else {
      fail("unknown FORMAT " + quoted_bytes(fmt) + " (record 0); expected BINARY, BINARY_IEEE_LITTLE_END or BINARY_IEEE_BIG_END");
    }

    if (const auto ft = file_.header.get("FILE_TYPE"); ft && trim(*ft) != "TIME_HISTORY") {
      fail("FILE_TYPE=" + quoted_bytes(*ft) + " (" + where(record_index("FILE_TYPE")) +
           ") is not a time history; only FILE_TYPE=TIME_HISTORY is read");
    }
    if (const auto dt = file_.header.get("DATA_TYPE")) {
      const auto t = trim(*dt);
      if (t == "SHORT_INTEGER") {
        L.data_type = Rpc3DataType::ShortInteger;
      } else if (t == "FLOATING_POINT") {
        L.data_type = Rpc3DataType::FloatingPoint;
      } else {
        fail("unknown DATA_TYPE " + quoted_bytes(*dt) + " (" + where(record_index("DATA_TYPE")) +
             "); expected SHORT_INTEGER or FLOATING_POINT");
      }
    }
    if (const auto tt = file_.header.get("TIME_TYPE")) L.time_type = std::string(trim(*tt));
    if (file_.header.contains("INT_FULL_SCALE")) {
      L.int_full_scale = static_cast<double>(required_integer("INT_FULL_SCALE", 1, 32767));
    }

    L.channels = required_integer("CHANNELS", 1, rpc3::kMaxChannels);
    L.pts_per_frame = required_integer("PTS_PER_FRAME", 1, rpc3::kMaxPtsPerGroup);
    L.pts_per_group = required_integer("PTS_PER_GROUP", 1, rpc3::kMaxPtsPerGroup);
    if (L.pts_per_group % L.pts_per_frame != 0) {
      fail("PTS_PER_GROUP=" + std::to_string(L.pts_per_group) + " (" + where(record_index("PTS_PER_GROUP")) +
           ") is not a multiple of PTS_PER_FRAME=" + std::to_string(L.pts_per_frame));
    }
    L.frames = required_integer("FRAMES", 0, std::numeric_limits<int>::max());

    const auto dt_text = file_.header.get("DELTA_T");
    if (!dt_text) fail("required key DELTA_T is missing from the header");
    const auto dt = parse_double(*dt_text);
    if (!dt || !std::isfinite(*dt) || *dt <= 0.0 || !std::isfinite(1.0 / *dt)) {
      fail("key DELTA_T (" + where(record_index("DELTA_T")) + "): value " + quoted_bytes(*dt_text) +
           " is not a positive time step in seconds");
    }
    // A time history holds rates up to 1 GHz (found by the fuzzer: DELTA_T=4.9E-83 passed the
    // check above and TimeHistory refused the rate with an exception the reader did not own).
    if (*dt < 1e-9) {
      fail("key DELTA_T (" + where(record_index("DELTA_T")) + "): value " + quoted_bytes(*dt_text) +
           " is below 1e-9 s, a sample rate above 1 GHz");
    }
    delta_t_ = *dt;
    // The text is the time step rounded to its digits: half a unit in its last digit (a hair
    // more, for the binary arithmetic on it) is how well the file knows its rate.
    if (const auto unit = last_digit_unit(*dt_text)) delta_t_precision_ = std::min(0.5, 0.5 * *unit / *dt * (1.0 + 1e-6));
  }

  void read_data() {
    Rpc3Layout& L = file_.layout;
    const std::uint64_t value_bytes = L.data_type == Rpc3DataType::ShortInteger ? 2 : 4;
    const auto channels = static_cast<std::uint64_t>(L.channels);
    const auto ppf = static_cast<std::uint64_t>(L.pts_per_frame);
    const auto ppg = static_cast<std::uint64_t>(L.pts_per_group);
    const std::uint64_t frames_per_group = ppg / ppf;
    const auto frames = static_cast<std::uint64_t>(L.frames);
    const std::uint64_t groups = (frames + frames_per_group - 1) / frames_per_group;
    L.groups = static_cast<long long>(groups);

    const std::uint64_t header_bytes = static_cast<std::uint64_t>(L.header_blocks) * rpc3::kBlockBytes;
    const std::uint64_t data_bytes = bytes_.size() - header_bytes;
    // Values per channel in the last group: a whole group when padded, only its frames when cut.
    const std::uint64_t last_frames = groups == 0 ? 0 : frames - (groups - 1) * frames_per_group;
    const auto mul3 = [](std::uint64_t a, std::uint64_t b, std::uint64_t c) -> std::optional<std::uint64_t> {
      const auto ab = mul(a, b);
      if (!ab) return std::nullopt;
      return mul(*ab, c);
    };
    const auto group_bytes = mul3(ppg, channels, value_bytes);
    const auto padded = group_bytes ? mul(*group_bytes, groups) : std::nullopt;
    const auto last_short = mul3(last_frames * ppf, channels, value_bytes);
    if (!padded || !last_short) {
      fail("header counts are absurd: CHANNELS=" + std::to_string(L.channels) + ", PTS_PER_GROUP=" +
           std::to_string(L.pts_per_group) + ", FRAMES=" + std::to_string(L.frames) + " overflow any file size");
    }
    const std::uint64_t cut = groups == 0 ? 0 : *padded - *group_bytes + *last_short;
    const auto round_to_block = [](std::uint64_t n) { return (n + rpc3::kBlockBytes - 1) / rpc3::kBlockBytes * rpc3::kBlockBytes; };
    const std::string counts = "CHANNELS=" + std::to_string(L.channels) + ", PTS_PER_FRAME=" +
                               std::to_string(L.pts_per_frame) + ", PTS_PER_GROUP=" + std::to_string(L.pts_per_group) +
                               ", FRAMES=" + std::to_string(L.frames) + ", " +
                               (value_bytes == 2 ? "SHORT_INTEGER" : "FLOATING_POINT");
    if (data_bytes == *padded || (data_bytes > *padded && data_bytes == round_to_block(*padded))) {
      L.last_group_short = false;
      if (data_bytes != *padded) {
        file_.warnings.push_back(std::to_string(data_bytes - *padded) + " bytes after the data (512-byte record fill)");
      }
    } else if (data_bytes == cut || (data_bytes > cut && data_bytes == round_to_block(cut))) {
      L.last_group_short = true;
    } else if (data_bytes < *padded) {
      fail("truncated: the header (" + counts + ") needs " + std::to_string(*padded) + " data bytes (" +
           std::to_string(cut) + " if the last group is cut short) after the " + std::to_string(header_bytes) +
           "-byte header, the file has " + std::to_string(data_bytes) + " (ends at byte offset " +
           std::to_string(bytes_.size()) + ")");
    } else {
      fail("header counts disagree with the file size: " + counts + " need " + std::to_string(*padded) +
           " data bytes after the " + std::to_string(header_bytes) + "-byte header, the file has " +
           std::to_string(data_bytes) + " (" + std::to_string(data_bytes - *padded) + " too many)");
    }

    // Length: FRAMES * PTS_PER_FRAME, or SAMPLES where a writer recorded a shorter true length.
    std::uint64_t samples = frames * ppf;
    if (const auto s = file_.header.get("SAMPLES")) {
      const auto n = parse_integer(*s);
      if (n && *n >= 0 && static_cast<std::uint64_t>(*n) <= samples) {
        samples = static_cast<std::uint64_t>(*n);
      } else {
        file_.warnings.push_back("SAMPLES=" + quoted_bytes(*s) + " ignored: not an integer in [0, FRAMES*PTS_PER_FRAME]");
      }
    }

    std::vector<signal::ChannelInfo> infos(static_cast<std::size_t>(channels));
    file_.scales.assign(infos.size(), 1.0);
    file_.lower_limits.assign(infos.size(), std::numeric_limits<double>::quiet_NaN());
    file_.upper_limits.assign(infos.size(), std::numeric_limits<double>::quiet_NaN());
    bool missing_scale = false;
    for (std::size_t c = 0; c < infos.size(); ++c) {
      const auto n = static_cast<long long>(c + 1);
      infos[c].name = unquote(file_.header.get(channel_key("DESC", n)).value_or("CH" + std::to_string(n)));
      infos[c].unit = unquote(file_.header.get(channel_key("UNITS", n)).value_or(""));
      if (L.data_type == Rpc3DataType::ShortInteger) {
        const std::string key = channel_key("SCALE", n);
        if (!file_.header.contains(key)) missing_scale = true;
        file_.scales[c] = channel_number(key, 1.0);
      }
      file_.lower_limits[c] = optional_number(channel_key("LOWER_LIMIT", n));
      file_.upper_limits[c] = optional_number(channel_key("UPPER_LIMIT", n));
    }
    if (missing_scale) file_.warnings.push_back("SCALE.CHAN_n missing for some channels: 1.0 used");

    // Bounded by the bytes present: samples * channels <= data_bytes / value_bytes.
    Eigen::MatrixXd data(static_cast<Eigen::Index>(samples), static_cast<Eigen::Index>(channels));
    const std::uint8_t* p = bytes_.data() + header_bytes;
    const bool big = L.endian == Rpc3Endian::Big;
    for (std::uint64_t g = 0; g < groups; ++g) {
      const bool last = g + 1 == groups;
      const std::uint64_t stored = (last && L.last_group_short) ? last_frames * ppf : ppg;
      const std::uint64_t first = g * ppg;
      for (std::uint64_t c = 0; c < channels; ++c) {
        const double scale = file_.scales[c];
        for (std::uint64_t i = 0; i < stored; ++i, p += value_bytes) {
          if (first + i >= samples) continue;  // padding
          double v = 0.0;
          if (value_bytes == 2) {
            v = static_cast<double>(rpc3::load_i16(p, big)) * scale;
          } else {
            v = static_cast<double>(rpc3::load_f32(p, big));
          }
          data(static_cast<Eigen::Index>(first + i), static_cast<Eigen::Index>(c)) = v;
        }
      }
    }
    file_.history = signal::TimeHistory(std::move(infos), 1.0 / delta_t_, std::move(data));
    file_.history.set_rate_precision(delta_t_precision_);
  }

  double optional_number(const std::string& key) const {
    const auto value = file_.header.get(key);
    if (!value) return std::numeric_limits<double>::quiet_NaN();
    return parse_double(*value).value_or(std::numeric_limits<double>::quiet_NaN());
  }

  // MTS asks for multi-word descriptions in double quotes; the quotes are not part of the name.
  static std::string unquote(std::string s) {
    if (s.size() >= 2 && s.front() == '"' && s.back() == '"') return s.substr(1, s.size() - 2);
    return s;
  }

  std::span<const std::uint8_t> bytes_;
  const std::string& name_;
  Rpc3File file_;
  std::vector<std::size_t> record_of_;  // file record index of each header entry
  double delta_t_ = 1.0;
  double delta_t_precision_ = 0.0;  // relative, from the digits of DELTA_T's text
};

}  // namespace

Rpc3File read_rpc3_from_memory(std::span<const std::uint8_t> bytes, const std::string& name) {
  return Reader(bytes, name).read();
}

Rpc3File read_rpc3(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  return read_rpc3_from_memory(
      std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), path);
}

}  // namespace rigdrive::io
