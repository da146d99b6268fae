// Streaming RPC III writer: the crash-safety argument is in rpc3_stream.hpp. The layout is the
// one rpc3.hpp describes; this file only ever writes FLOATING_POINT little-endian (a recording
// keeps what was measured, unquantized).

#include "rigdrive/io/rpc3_stream.hpp"

#include "number_text.hpp"
#include "rigdrive/io/file_error.hpp"
#include "rpc3_format.hpp"
#include "rpc3_header_builder.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace rigdrive::io {
namespace {

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument("Rpc3StreamWriter: " + what); }

// The stream's own record besides the writers' (rpc3_header_builder.hpp): RIGDRIVE_PARTIAL.
bool is_writer_key(const std::string& key) { return rpc3::is_writer_key(key) || key == partial_key; }

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// A rename or a new directory entry is durable only once the directory itself is synced.
void sync_directory(const std::string& path) {
  const int dfd = ::open(directory_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

long long ceil_div(long long a, long long b) { return (a + b - 1) / b; }

}  // namespace

Rpc3StreamWriter::Rpc3StreamWriter(std::string path, std::vector<signal::ChannelInfo> channels, double sample_rate_hz,
                                   Rpc3StreamOptions options)
    : path_(std::move(path)),
      partial_path_(path_ + partial_suffix),
      channels_(std::move(channels)),
      sample_rate_hz_(sample_rate_hz),
      options_(std::move(options)) {
  const long long n = static_cast<long long>(channels_.size());
  if (n < 1 || n > rpc3::kMaxChannels) {
    invalid("channel count " + std::to_string(n) + " outside [1, " + std::to_string(rpc3::kMaxChannels) + "]");
  }
  if (!(sample_rate_hz_ > 0.0) || !std::isfinite(sample_rate_hz_) || sample_rate_hz_ > 1e9) {
    invalid("sample rate " + detail::format_double(sample_rate_hz_) + " Hz is not positive, finite and at most 1 GHz");
  }
  const long long ppf = options_.pts_per_frame;
  if (ppf < 2 || ppf > 16384 || (ppf & (ppf - 1)) != 0) {
    invalid("pts_per_frame " + std::to_string(ppf) + " is not a power of two in [2, 16384]");
  }
  if (options_.frames_per_group < 1 || options_.frames_per_group * ppf > rpc3::kMaxPtsPerGroup) {
    invalid("frames_per_group " + std::to_string(options_.frames_per_group) + " out of range");
  }
  if (options_.reserve_samples < 0) invalid("reserve_samples " + std::to_string(options_.reserve_samples) + " is negative");
  if (path_.empty()) invalid("empty path");

  auto add = [this](std::string key, std::string value) {
    rpc3::add_record(records_, "Rpc3StreamWriter", std::move(key), std::move(value));
  };
  pts_per_group_ = ppf * options_.frames_per_group;
  add("FORMAT", "BINARY_IEEE_LITTLE_END");
  add("NUM_HEADER_BLOCKS", "0");
  add("NUM_PARAMS", "0");
  add("FILE_TYPE", "TIME_HISTORY");
  add("TIME_TYPE", options_.time_type == Rpc3TimeType::Drive ? "DRIVE" : "RESPONSE");
  add("DELTA_T", detail::delta_t_text(sample_rate_hz_));
  add("CHANNELS", std::to_string(n));
  const std::string date = options_.date ? *options_.date : rpc3::date_now();
  if (!date.empty()) add("DATE", date);
  if (!options_.operation.empty()) add("OPERATION", options_.operation);
  add("DATA_TYPE", "FLOATING_POINT");
  add("PTS_PER_FRAME", std::to_string(ppf));
  add("PTS_PER_GROUP", std::to_string(pts_per_group_));
  frames_record_ = records_.size();
  add("FRAMES", "0");
  samples_record_ = records_.size();
  add("SAMPLES", "0");
  partial_record_ = records_.size();
  add(partial_key, "YES");
  add("HALF_FRAMES", "0");
  add("REPEATS", "1");
  for (long long c = 0; c < n; ++c) {
    const auto& info = channels_[static_cast<std::size_t>(c)];
    add(channel_key("DESC", c + 1), rpc3::quoted_if_spaced(info.name.empty() ? "CH" + std::to_string(c + 1) : info.name));
    add(channel_key("UNITS", c + 1), rpc3::quoted_if_spaced(info.unit));
    add(channel_key("SCALE", c + 1), "1.0");
    add(channel_key("LOWER_LIMIT", c + 1), "-1.0");
    add(channel_key("UPPER_LIMIT", c + 1), "1.0");
  }
  for (const auto& r : options_.extra.records()) {
    if (is_writer_key(r.key)) invalid("header key " + r.key + " is the writer's own; it cannot be passed in extra");
    add(r.key, r.value);
  }
  header_size_ = static_cast<long long>(rpc3::finish_header(records_));
  group_size_ = pts_per_group_ * n * 4;
  group_.assign(static_cast<std::size_t>(pts_per_group_ * n), 0.0f);

  fd_ = ::open(partial_path_.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) throw FileError(partial_path_, std::string("cannot create the recording: ") + std::strerror(errno));
  try {
    reserve_groups(std::max(1LL, ceil_div(options_.reserve_samples, pts_per_group_)));
    if (::fsync(fd_) != 0) fail(partial_path_, "fsync");
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  sync_directory(partial_path_);
}

Rpc3StreamWriter::~Rpc3StreamWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void Rpc3StreamWriter::fail(const std::string& file, const std::string& step) const {
  throw FileError(file, step + " failed: " + std::strerror(errno));
}

void Rpc3StreamWriter::pwrite_all(int fd, const std::uint8_t* data, std::size_t size, long long offset,
                                  const std::string& file, const char* what) const {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t w = ::pwrite(fd, data + done, size - done, static_cast<off_t>(offset) + static_cast<off_t>(done));
    if (w < 0) {
      if (errno == EINTR) continue;
      fail(file, std::string("writing ") + what + " at byte offset " + std::to_string(offset + static_cast<long long>(done)));
    }
    done += static_cast<std::size_t>(w);
  }
}

std::vector<std::uint8_t> Rpc3StreamWriter::header_bytes(long long frames, long long samples, bool partial) const {
  std::vector<Rpc3Record> records = records_;
  records[frames_record_].value = std::to_string(frames);
  records[samples_record_].value = std::to_string(samples);
  records[partial_record_].value = partial ? "YES" : "NO";
  std::vector<std::uint8_t> out(static_cast<std::size_t>(header_size_), 0);
  rpc3::store_records(records, out.data());
  return out;
}

void Rpc3StreamWriter::write_header(long long frames, long long samples, bool partial) {
  const auto bytes = header_bytes(frames, samples, partial);
  pwrite_all(fd_, bytes.data(), bytes.size(), 0, partial_path_, "the header");
}

// The file is header + reserved groups, and FRAMES says so: readers take it as a padded record of
// that many frames of which SAMPLES are real.
void Rpc3StreamWriter::reserve_groups(long long groups) {
  if (groups * options_.frames_per_group > std::numeric_limits<int>::max()) {
    throw FileError(partial_path_, "the recording outgrew what FRAMES can count (" +
                                       std::to_string(groups * options_.frames_per_group) + " frames)");
  }
  if (::ftruncate(fd_, static_cast<off_t>(header_size_ + groups * group_size_)) != 0) {
    fail(partial_path_, "reserving " + std::to_string(groups) + " data groups");
  }
  reserved_groups_ = groups;
  write_header(groups * options_.frames_per_group, flushed_samples_, true);
}

void Rpc3StreamWriter::write_group(long long group) {
  if (group >= reserved_groups_) reserve_groups(std::max(group + 1, 2 * reserved_groups_));
  // Little-endian float32 of the buffer, channel after channel (the group's on-disk layout).
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(group_size_));
  for (std::size_t i = 0; i < group_.size(); ++i) rpc3::store_f32(bytes.data() + 4 * i, group_[i], false);
  pwrite_all(fd_, bytes.data(), bytes.size(), header_size_ + group * group_size_, partial_path_,
             ("data group " + std::to_string(group)).c_str());
}

void Rpc3StreamWriter::append(std::span<const double> frame) {
  if (fd_ < 0) invalid("append after close (" + path_ + ")");
  const long long n = channels();
  if (static_cast<long long>(frame.size()) != n) {
    invalid(std::to_string(frame.size()) + " values for " + std::to_string(n) + " channels (" + path_ + ")");
  }
  const long long i = samples_ % pts_per_group_;
  for (long long c = 0; c < n; ++c) {
    const double x = frame[static_cast<std::size_t>(c)];
    if (!std::isfinite(x) || std::fabs(x) > std::numeric_limits<float>::max()) {
      invalid("channel " + std::to_string(c + 1) + " (" + channels_[static_cast<std::size_t>(c)].name + ") value " +
              detail::format_double(x) + " at sample " + std::to_string(samples_) + " does not fit float32 (" + path_ + ")");
    }
    group_[static_cast<std::size_t>(c * pts_per_group_ + i)] = static_cast<float>(x);
  }
  ++samples_;
  if (i + 1 == pts_per_group_) write_group(samples_ / pts_per_group_ - 1);
}

void Rpc3StreamWriter::flush() {
  if (fd_ < 0) invalid("flush after close (" + path_ + ")");
  const long long filled = samples_ % pts_per_group_;
  if (filled > 0) {
    // The group being filled goes out padded with each channel's last value; the next append
    // overwrites the padding, and readers ignore it beyond SAMPLES.
    const long long n = channels();
    for (long long c = 0; c < n; ++c) {
      float* ch = group_.data() + c * pts_per_group_;
      std::fill(ch + filled, ch + pts_per_group_, ch[filled - 1]);
    }
    write_group(samples_ / pts_per_group_);
  }
  // Data before the count that claims it: never a header promising samples not on disk.
  if (::fdatasync(fd_) != 0) fail(partial_path_, "fdatasync");
  write_header(reserved_groups_ * options_.frames_per_group, samples_, true);
  flushed_samples_ = samples_;
}

void Rpc3StreamWriter::set_record(std::string_view key, std::string value) {
  if (value.size() >= rpc3::kValueBytes) {
    invalid("header value of " + std::string(key) + " has " + std::to_string(value.size()) + " characters, at most " +
            std::to_string(rpc3::kValueBytes - 1) + " fit");
  }
  for (std::size_t i = 0; i < records_.size(); ++i) {
    if (records_[i].key == key && !is_writer_key(records_[i].key)) {
      records_[i].value = std::move(value);
      return;
    }
  }
  invalid("header key " + std::string(key) + " was not reserved in options.extra when " + partial_path_ + " was created");
}

void Rpc3StreamWriter::close() {
  if (fd_ < 0) return;
  struct Closer {
    int& fd;
    ~Closer() {
      if (fd >= 0) ::close(fd);
      fd = -1;
    }
  } closer{fd_};
  flush();
  const long long frames = ceil_div(samples_, options_.pts_per_frame);
  const long long groups = ceil_div(frames, options_.frames_per_group);

  std::string tmpl = path_ + ".tmp.XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  int out = ::mkstemp(name.data());
  if (out < 0) throw FileError(path_, "cannot create temporary file " + tmpl + ": " + std::strerror(errno));
  const std::string tmp(name.data());
  try {
    const auto header = header_bytes(frames, samples_, false);
    pwrite_all(out, header.data(), header.size(), 0, tmp, "the final header");
    // The data as it is on disk in the partial file, copied by the kernel (no buffer that grows
    // with the recording); read/write where copy_file_range is not supported.
    const long long total = groups * group_size_;
    long long done = 0;
    while (done < total) {
      loff_t in_off = header_size_ + done;
      loff_t out_off = header_size_ + done;
      const ssize_t c = ::copy_file_range(fd_, &in_off, out, &out_off, static_cast<std::size_t>(total - done), 0);
      if (c > 0) {
        done += c;
        continue;
      }
      if (c < 0 && errno == EINTR) continue;
      if (c == 0) throw FileError(partial_path_, "ends before its flushed data (byte " + std::to_string(header_size_ + done) + ")");
      if (errno != EXDEV && errno != ENOSYS && errno != EINVAL && errno != EOPNOTSUPP) fail(tmp, "copying the data");
      std::vector<std::uint8_t> chunk(static_cast<std::size_t>(std::min<long long>(total - done, 1 << 20)));
      const ssize_t r = ::pread(fd_, chunk.data(), chunk.size(), static_cast<off_t>(header_size_ + done));
      if (r <= 0) fail(partial_path_, "reading back the data at byte " + std::to_string(header_size_ + done));
      pwrite_all(out, chunk.data(), static_cast<std::size_t>(r), header_size_ + done, tmp, "the data");
      done += r;
    }
    const mode_t mask = ::umask(0);
    ::umask(mask);
    if (::fchmod(out, static_cast<mode_t>(0666 & ~mask)) != 0) fail(tmp, "chmod");
    if (::fsync(out) != 0) fail(tmp, "fsync");
    const int rc = ::close(out);
    out = -1;
    if (rc != 0) fail(tmp, "close");
  } catch (...) {
    if (out >= 0) ::close(out);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::rename(tmp.c_str(), path_.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw FileError(path_, "rename from " + tmp + " failed: " + reason);
  }
  sync_directory(path_);
  // The finished file is durable: the partial one is no longer needed.
  ::unlink(partial_path_.c_str());
  sync_directory(partial_path_);
}

}  // namespace rigdrive::io
