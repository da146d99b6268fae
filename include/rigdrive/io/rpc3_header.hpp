#pragma once
// The header of an RPC III file: an ordered list of keyword/value records, exactly as stored
// (every key kept, in file order, so a file read and written back keeps vendor keys such as
// NCODE_STAT1_CHAN_n or PARENT_1). Values are the stored text with NUL padding removed.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rigdrive::io {

struct Rpc3Record {
  std::string key;    // at most 31 characters in the file (32-byte field, NUL terminated)
  std::string value;  // at most 95 characters in the file (96-byte field)
};

class Rpc3Header {
 public:
  const std::vector<Rpc3Record>& records() const { return records_; }
  std::size_t size() const { return records_.size(); }
  bool empty() const { return records_.empty(); }

  // Value of the first record with this key, or nullopt.
  std::optional<std::string> get(std::string_view key) const;
  bool contains(std::string_view key) const { return find(key) != nullptr; }
  // Replaces the value of the first record with this key, or appends a new record.
  void set(std::string key, std::string value);
  // Appends a record even if the key exists (files with repeated keys are kept as they are).
  void append(std::string key, std::string value);
  // Removes every record with this key; returns how many were removed.
  std::size_t erase(std::string_view key);

  const Rpc3Record* find(std::string_view key) const;

 private:
  std::vector<Rpc3Record> records_;
};

// Per-channel keys are "<PREFIX>.CHAN_<n>" with n counted from 1.
std::string channel_key(std::string_view prefix, long long channel_number);

}  // namespace rigdrive::io
