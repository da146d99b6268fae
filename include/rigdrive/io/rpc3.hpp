#pragma once
// RPC III time-history files (.drv drives, .rsp responses, .tim): MTS's format, which RPC, nCode,
// Simcenter and rig engineers' own tools exchange.
//
// Layout (MTS "RPC III file format"; confirmed against pyRPC3 and the `rpc3` module, and against
// a real nCode file in tests/data):
//   header  NUM_HEADER_BLOCKS blocks of 512 bytes = 4 records of 128 bytes each; a record is a
//           32-byte key and a 96-byte value, ASCII, NUL padded. The first three records are
//           position-fixed: FORMAT, NUM_HEADER_BLOCKS, NUM_PARAMS. Unused records are all NUL.
//   data    right after the header, group by group; inside a group channel by channel, each
//           channel PTS_PER_GROUP samples (= frames_per_group * PTS_PER_FRAME) in a row.
//           SHORT_INTEGER: int16, value = int16 * SCALE.CHAN_n. FLOATING_POINT: float32, value
//           as stored (SCALE is not applied, as pyRPC3 and rpc3 do). BINARY and
//           BINARY_IEEE_LITTLE_END are little-endian, BINARY_IEEE_BIG_END big-endian.
//           The record holds FRAMES * PTS_PER_FRAME samples per channel. FRAMES need not be a
//           multiple of the frames per group: the last group is then either padded to full size
//           (MTS; padding is zeros or the last value, ignored on reading) or, as some writers
//           do, cut short to the frames it holds. Both read right.
//   SAMPLES (not an MTS key; written by the `rpc3` Python module and by us when the record is not
//           a whole number of frames) gives the true length; the reader honours it when it is
//           not more than FRAMES * PTS_PER_FRAME.
//   DELTA_T  the time step as text. MTS and nCode write 7 significant digits (4.882812E-03 for
//           204.8 Hz): the reader gives the history 1 / DELTA_T and, as its rate_precision(), half
//           a unit in the text's last digit (signal/sample_rate.hpp compares rates with it). The
//           writer gives the digits the rate needs to read back exactly, at least 7.
//   HALF_FRAMES and REPEATS are playback hints for RPC software; they are kept and written back
//           but do not change how many samples the data holds.
//
// Reading never trusts the header: every count is checked against the actual byte count before
// anything is allocated, and a bad file raises FileError naming the file, the key or record and
// the byte offset.

#include "rigdrive/io/rpc3_header.hpp"
#include "rigdrive/signal/time_history.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace rigdrive::io {

enum class Rpc3Endian { Little, Big };
enum class Rpc3DataType { ShortInteger, FloatingPoint };
// TIME_TYPE: DRIVE for drive files (.drv), RESPONSE for responses (.rsp, .tim).
enum class Rpc3TimeType { Drive, Response };
// How the writer fills the unused tail of the last frame/group.
enum class Rpc3Padding {
  LastValue,  // hold the last sample: a drive padded this way holds the actuator still
  Zeros,
};

// What the data section of a file looks like, as the reader found it.
struct Rpc3Layout {
  Rpc3Endian endian = Rpc3Endian::Little;
  Rpc3DataType data_type = Rpc3DataType::ShortInteger;
  std::string format;       // FORMAT as stored, e.g. "BINARY"
  std::string time_type;    // TIME_TYPE as stored ("" if absent)
  long long channels = 0;
  long long pts_per_frame = 0;
  long long pts_per_group = 0;
  long long frames = 0;
  long long groups = 0;
  long long header_blocks = 0;
  bool last_group_short = false;  // the file cut its last group short instead of padding it
  double int_full_scale = 32752;  // INT_FULL_SCALE, 32752 when absent
};

// A file as read: the signal, the full header (every record, in order) and the layout.
struct Rpc3File {
  signal::TimeHistory history;
  Rpc3Header header;
  Rpc3Layout layout;
  std::vector<double> scales;        // SCALE.CHAN_n per channel (1.0 for FLOATING_POINT files)
  std::vector<double> lower_limits;  // LOWER_LIMIT.CHAN_n, NaN if absent or not a number
  std::vector<double> upper_limits;  // UPPER_LIMIT.CHAN_n, NaN if absent or not a number
  std::vector<std::string> warnings; // tolerated oddities (missing SCALE, trailing bytes, ...)
};

// Reads an RPC III time-history file. Throws FileError for anything it cannot read correctly.
Rpc3File read_rpc3(const std::string& path);
// Same, from bytes in memory (fuzzing, network); `name` is used in error messages.
Rpc3File read_rpc3_from_memory(std::span<const std::uint8_t> bytes, const std::string& name = "<memory>");

struct Rpc3WriteOptions {
  bool floating_point = false;  // FLOATING_POINT (float32) instead of scaled SHORT_INTEGER
  Rpc3Endian endian = Rpc3Endian::Little;
  Rpc3TimeType time_type = Rpc3TimeType::Drive;
  long long pts_per_frame = 1024;  // a power of two (MTS: 256..8192)
  long long frames_per_group = 2;  // PTS_PER_GROUP = frames_per_group * pts_per_frame
  long long int_full_scale = 32752;  // MTS default: 2^15 - 16, headroom below the int16 limit
  Rpc3Padding padding = Rpc3Padding::LastValue;
  // Cut the last group short instead of padding it. Not MTS's layout; some third-party writers
  // do it, and tests use it to prove the reader copes.
  bool short_last_group = false;
  // DATE value; nullopt writes the current UTC time, "" leaves the key out (byte-reproducible
  // files, e.g. for "same seed gives the same file").
  std::optional<std::string> date;
  std::string operation = "rigdrive";  // OPERATION: the program that made the file
  // Per-channel LOWER_LIMIT/UPPER_LIMIT; empty writes -1.0/1.0 (fraction of full scale, as nCode
  // writes them). Otherwise one (lower, upper) pair per channel.
  std::vector<std::pair<double, double>> limits;
  // Further records written after the ones the writer owns, in their order (e.g. the header of a
  // file read earlier). Records the writer computes itself (FORMAT, NUM_*, CHANNELS, DELTA_T,
  // PTS_*, FRAMES, SAMPLES, DATA_TYPE, INT_FULL_SCALE, FILE_TYPE, TIME_TYPE, DATE, OPERATION,
  // DESC/UNITS/SCALE.CHAN_n, and LOWER/UPPER_LIMIT.CHAN_n when `limits` is given) are skipped
  // here; everything else is kept.
  Rpc3Header extra;
};

// Quantization error of one channel: what a reader of the file gets back minus what was given.
struct ChannelQuantization {
  std::string name;
  double scale = 1.0;          // SCALE.CHAN_n written (1.0 for FLOATING_POINT)
  double max_abs_error = 0.0;  // in the channel's unit
  double rms = 0.0;            // RMS of the channel as given
  double max_error_over_rms = 0.0;  // max_abs_error / rms (0 for an all-zero channel)
};

struct QuantizationReport {
  bool floating_point = false;
  std::vector<ChannelQuantization> channels;
  double worst_max_error_over_rms() const;
};

// The bytes of an RPC III file for `history` (header and data), and the quantization report.
// Throws std::invalid_argument for unwritable input (NaN/Inf, empty, names too long, bad sizes).
std::vector<std::uint8_t> encode_rpc3(const signal::TimeHistory& history, const Rpc3WriteOptions& options,
                                      QuantizationReport* report = nullptr);

// Writes `history` to `path` atomically (temp file + rename). Returns the quantization report.
QuantizationReport write_rpc3(const std::string& path, const signal::TimeHistory& history,
                              const Rpc3WriteOptions& options = {});
// Writes a file read earlier back, keeping every record of its header that the writer does not
// compute; its data type, endianness, frame size and time type are kept unless `options` is
// passed explicitly by the other overload.
QuantizationReport write_rpc3(const std::string& path, const Rpc3File& file);

// The options that reproduce `file`'s layout and header records.
Rpc3WriteOptions options_like(const Rpc3File& file);

// Human-readable table of the report, one line per channel.
std::string format_quantization_report(const QuantizationReport& report);

}  // namespace rigdrive::io
