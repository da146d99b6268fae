#include "rpc3_header_builder.hpp"

#include "rpc3_format.hpp"

#include <algorithm>
#include <array>
#include <ctime>
#include <stdexcept>

namespace rigdrive::io::rpc3 {

bool is_writer_key(std::string_view key) {
  static constexpr std::array<std::string_view, 17> owned = {
      "FORMAT",        "NUM_HEADER_BLOCKS", "NUM_PARAMS", "FILE_TYPE", "TIME_TYPE",   "DELTA_T",
      "CHANNELS",      "DATE",              "OPERATION",  "DATA_TYPE", "INT_FULL_SCALE",
      "PTS_PER_FRAME", "PTS_PER_GROUP",     "FRAMES",     "SAMPLES",   "HALF_FRAMES", "REPEATS"};
  if (std::find(owned.begin(), owned.end(), key) != owned.end()) return true;
  for (std::string_view prefix : {"DESC.CHAN_", "UNITS.CHAN_", "SCALE.CHAN_", "LOWER_LIMIT.CHAN_", "UPPER_LIMIT.CHAN_"}) {
    if (key.starts_with(prefix)) return true;
  }
  return false;
}

void add_record(std::vector<Rpc3Record>& records, std::string_view who, std::string key, std::string value) {
  if (key.empty() || key.size() >= kKeyBytes) {
    throw std::invalid_argument(std::string(who) + ": header key '" + key + "' must have 1 to " +
                                std::to_string(kKeyBytes - 1) + " characters");
  }
  if (value.size() >= kValueBytes) {
    throw std::invalid_argument(std::string(who) + ": header value of " + key + " has " + std::to_string(value.size()) +
                                " characters, at most " + std::to_string(kValueBytes - 1) + " fit");
  }
  records.push_back({std::move(key), std::move(value)});
}

std::size_t finish_header(std::vector<Rpc3Record>& records) {
  const auto num_params = static_cast<long long>(records.size());
  const long long blocks = (num_params + kRecordsPerBlock - 1) / kRecordsPerBlock;
  records[1].value = std::to_string(blocks);
  records[2].value = std::to_string(num_params);
  return static_cast<std::size_t>(blocks) * kBlockBytes;
}

void store_records(const std::vector<Rpc3Record>& records, std::uint8_t* out) {
  for (std::size_t i = 0; i < records.size(); ++i) {
    std::uint8_t* p = out + i * kRecordBytes;
    std::copy(records[i].key.begin(), records[i].key.end(), p);
    std::copy(records[i].value.begin(), records[i].value.end(), p + kKeyBytes);
  }
}

std::string date_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%H:%M:%S %d-%b-%Y", &tm);
  return buf;
}

std::string quoted_if_spaced(const std::string& s) {
  if (s.find(' ') != std::string::npos && !(s.size() >= 2 && s.front() == '"' && s.back() == '"')) return "\"" + s + "\"";
  return s;
}

}  // namespace rigdrive::io::rpc3
