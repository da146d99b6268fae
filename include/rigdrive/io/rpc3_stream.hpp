#pragma once
// Streaming RPC III writer for recordings that must survive a crash: samples are appended as they
// arrive, flush() puts them on disk, and close() makes the finished file appear atomically. Memory
// is one data group, whatever the length of the recording.
//
// While recording, the file is PATH.partial (FLOATING_POINT, little-endian) and its header says
// RIGDRIVE_PARTIAL=YES. Its data section is reserved ahead (Rpc3StreamOptions::reserve_samples,
// grown by doubling when exceeded) and FRAMES covers the whole reservation; SAMPLES says how many
// samples are on disk. Every RPC III reader that honours SAMPLES (ours, the `rpc3` module, the
// numpy reference in tests/io) therefore reads a partial file, at any moment, as the recording up
// to the last flush.
//
// Why that is crash-safe: a flush writes the data first, waits for it to reach the disk
// (fdatasync), and only then rewrites the header with the new SAMPLES. The header record is one
// 128-byte record inside one page, so a killed process leaves either the old or the new count,
// and the old count never claims more than is on disk. Only growing past the reservation changes
// the file size and FRAMES, two system calls apart: a kill exactly between them leaves a file
// whose size is ahead of FRAMES (readers refuse it). Reserving the expected length avoids growth.
//
// close(): the last flush, then the final file is written beside it (header with the true FRAMES
// and SAMPLES, RIGDRIVE_PARTIAL=NO, the data copied in the kernel), fsync'd and renamed to PATH;
// only then is PATH.partial removed. A crash during close leaves the partial file, still whole.

#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/io/rpc3_header.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace rigdrive::io {

inline constexpr const char* partial_suffix = ".partial";
inline constexpr const char* partial_key = "RIGDRIVE_PARTIAL";

struct Rpc3StreamOptions {
  Rpc3TimeType time_type = Rpc3TimeType::Response;
  long long pts_per_frame = 256;   // a power of two; also the padding a finished file carries at most
  long long frames_per_group = 1;  // PTS_PER_GROUP = frames_per_group * pts_per_frame
  long long reserve_samples = 0;   // data space reserved at open (0: one group)
  std::optional<std::string> date; // DATE; nullopt = now (UTC), "" = left out
  std::string operation = "rigdrive";
  // Records written after the writer's own (keys the writer computes are refused). Their values
  // can be changed later with set_record(), e.g. counts known only at the end of a recording.
  Rpc3Header extra;
};

class Rpc3StreamWriter {
 public:
  // Creates PATH.partial (replacing a stale one) with the header and the reservation. Throws
  // std::invalid_argument for bad channels, rate or options, FileError when the file cannot be
  // created.
  Rpc3StreamWriter(std::string path, std::vector<signal::ChannelInfo> channels, double sample_rate_hz,
                   Rpc3StreamOptions options = {});
  // Without close() the partial file stays as it is, as after a crash (its unflushed tail is lost).
  ~Rpc3StreamWriter();
  Rpc3StreamWriter(const Rpc3StreamWriter&) = delete;
  Rpc3StreamWriter& operator=(const Rpc3StreamWriter&) = delete;

  // One sample of every channel, in channel order. Throws std::invalid_argument for a wrong size or
  // a value float32 cannot hold (NaN, Inf, beyond its range), naming the channel and the sample;
  // FileError when the file cannot be written.
  void append(std::span<const double> frame);
  // Everything appended so far on disk, then SAMPLES (and changed records) in the header.
  void flush();
  // Changes the value of a record passed in options.extra; written by the next flush or close.
  void set_record(std::string_view key, std::string value);
  // Finishes the file (see above). The writer is closed afterwards, also when this throws.
  void close();

  long long samples() const { return samples_; }
  long long flushed_samples() const { return flushed_samples_; }
  long long channels() const { return static_cast<long long>(channels_.size()); }
  bool closed() const { return fd_ < 0; }
  const std::string& path() const { return path_; }
  const std::string& partial_path() const { return partial_path_; }

 private:
  std::vector<std::uint8_t> header_bytes(long long frames, long long samples, bool partial) const;
  void write_header(long long frames, long long samples, bool partial);
  void write_group(long long group);
  void reserve_groups(long long groups);
  void pwrite_all(int fd, const std::uint8_t* data, std::size_t size, long long offset, const std::string& file,
                  const char* what) const;
  [[noreturn]] void fail(const std::string& file, const std::string& step) const;

  std::string path_;
  std::string partial_path_;
  std::vector<signal::ChannelInfo> channels_;
  double sample_rate_hz_ = 0;
  Rpc3StreamOptions options_;
  std::vector<Rpc3Record> records_;  // the header, with FRAMES/SAMPLES/PARTIAL filled in per write
  std::size_t frames_record_ = 0, samples_record_ = 0, partial_record_ = 0;
  long long header_size_ = 0;        // bytes
  long long pts_per_group_ = 0;
  long long group_size_ = 0;         // bytes
  long long reserved_groups_ = 0;
  std::vector<float> group_;         // the group being filled, channel after channel
  long long samples_ = 0;
  long long flushed_samples_ = 0;
  int fd_ = -1;
};

}  // namespace rigdrive::io
