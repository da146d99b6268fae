#include "rigdrive/io/rpc3_header.hpp"

#include <algorithm>

namespace rigdrive::io {

const Rpc3Record* Rpc3Header::find(std::string_view key) const {
  for (const auto& r : records_) {
    if (r.key == key) return &r;
  }
  return nullptr;
}

std::optional<std::string> Rpc3Header::get(std::string_view key) const {
  const Rpc3Record* r = find(key);
  if (r == nullptr) return std::nullopt;
  return r->value;
}

void Rpc3Header::set(std::string key, std::string value) {
  for (auto& r : records_) {
    if (r.key == key) {
      r.value = std::move(value);
      return;
    }
  }
  records_.push_back({std::move(key), std::move(value)});
}

void Rpc3Header::append(std::string key, std::string value) {
  records_.push_back({std::move(key), std::move(value)});
}

std::size_t Rpc3Header::erase(std::string_view key) {
  const auto before = records_.size();
  records_.erase(std::remove_if(records_.begin(), records_.end(), [&](const Rpc3Record& r) { return r.key == key; }),
                 records_.end());
  return before - records_.size();
}

std::string channel_key(std::string_view prefix, long long channel_number) {
  std::string k(prefix);
  k += ".CHAN_";
  k += std::to_string(channel_number);
  return k;
}

}  // namespace rigdrive::io
