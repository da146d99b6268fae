// RPC III writer: MTS's layout (rpc3.hpp), the last group padded to full size, per-channel
// integer scaling chosen so that nothing clips, and a report of what the quantization cost.

#include "rigdrive/io/rpc3.hpp"

#include "number_text.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rpc3_format.hpp"
#include "rpc3_header_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rigdrive::io {
namespace {

using detail::parse_double;

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument("write_rpc3: " + what); }

// "%.6E" with an upper-case exponent, as RPC III headers carry reals (e.g. 7.384259E-03).
std::string e_format(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*E", digits, x);
  return buf;
}

// SCALE for a channel whose largest magnitude is `peak`: the scale as written in the header (so
// quantizing with it matches what any reader reconstructs), never so small that peak / scale
// exceeds INT_FULL_SCALE.
double choose_scale(double peak, double int_full_scale) {
  if (peak == 0.0) return *parse_double(e_format(1.0 / int_full_scale, 6));  // all-zero channel: any scale is exact
  double target = peak / int_full_scale;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const double written = *parse_double(e_format(target, 6));
    if (written > 0.0 && peak / written <= int_full_scale) return written;
    target *= 1.0 + 2e-6;
  }
  return *parse_double(e_format(target, 16));
}

void validate(const signal::TimeHistory& th, const Rpc3WriteOptions& o) {
  if (th.channels() < 1 || th.channels() > rpc3::kMaxChannels) {
    invalid("channel count " + std::to_string(th.channels()) + " outside [1, " + std::to_string(rpc3::kMaxChannels) + "]");
  }
  if (th.samples() < 1) invalid("the time history has no samples");
  if (!(th.sample_rate() > 0.0) || !std::isfinite(th.sample_rate())) {
    invalid("sample rate " + detail::format_double(th.sample_rate()) + " Hz is not positive and finite");
  }
  const long long ppf = o.pts_per_frame;
  if (ppf < 2 || ppf > 16384 || (ppf & (ppf - 1)) != 0) {
    invalid("pts_per_frame " + std::to_string(ppf) + " is not a power of two in [2, 16384]");
  }
  if (o.frames_per_group < 1 || o.frames_per_group * ppf > rpc3::kMaxPtsPerGroup) {
    invalid("frames_per_group " + std::to_string(o.frames_per_group) + " out of range");
  }
  if (o.int_full_scale < 1 || o.int_full_scale > 32767) {
    invalid("int_full_scale " + std::to_string(o.int_full_scale) + " outside [1, 32767]");
  }
  if (!o.limits.empty() && static_cast<Eigen::Index>(o.limits.size()) != th.channels()) {
    invalid(std::to_string(o.limits.size()) + " limit pairs for " + std::to_string(th.channels()) + " channels");
  }
  for (Eigen::Index c = 0; c < th.channels(); ++c) {
    if (!th.channel(c).allFinite()) {
      Eigen::Index bad = 0;
      while (std::isfinite(th(bad, c))) ++bad;
      invalid("channel " + std::to_string(c + 1) + " (" + th.info(c).name + ") has a non-finite value at sample " +
              std::to_string(bad));
    }
    if (o.floating_point && th.channel(c).cwiseAbs().maxCoeff() > std::numeric_limits<float>::max()) {
      invalid("channel " + std::to_string(c + 1) + " (" + th.info(c).name + ") exceeds the float32 range");
    }
  }
}

}  // namespace

double QuantizationReport::worst_max_error_over_rms() const {
  double worst = 0.0;
  for (const auto& c : channels) worst = std::max(worst, c.max_error_over_rms);
  return worst;
}

std::vector<std::uint8_t> encode_rpc3(const signal::TimeHistory& th, const Rpc3WriteOptions& o,
                                      QuantizationReport* report) {
  validate(th, o);
  const Eigen::Index n = th.samples();
  const Eigen::Index channels = th.channels();
  const long long ppf = o.pts_per_frame;
  const long long ppg = ppf * o.frames_per_group;
  const long long frames = (static_cast<long long>(n) + ppf - 1) / ppf;
  const long long groups = (frames + o.frames_per_group - 1) / o.frames_per_group;
  const double ifs = static_cast<double>(o.int_full_scale);

  std::vector<double> scales(static_cast<std::size_t>(channels), 1.0);
  if (!o.floating_point) {
    for (Eigen::Index c = 0; c < channels; ++c) {
      scales[static_cast<std::size_t>(c)] = choose_scale(th.channel(c).cwiseAbs().maxCoeff(), ifs);
    }
  }

  std::vector<Rpc3Record> records;
  auto add = [&records](std::string key, std::string value) {
    rpc3::add_record(records, "write_rpc3", std::move(key), std::move(value));
  };
  add("FORMAT", o.endian == Rpc3Endian::Big ? "BINARY_IEEE_BIG_END" : "BINARY_IEEE_LITTLE_END");
  add("NUM_HEADER_BLOCKS", "0");  // filled in below, once the record count is known
  add("NUM_PARAMS", "0");
  add("FILE_TYPE", "TIME_HISTORY");
  add("TIME_TYPE", o.time_type == Rpc3TimeType::Drive ? "DRIVE" : "RESPONSE");
  add("DELTA_T", detail::delta_t_text(th.sample_rate()));
  add("CHANNELS", std::to_string(channels));
  const std::string date = o.date ? *o.date : rpc3::date_now();
  if (!date.empty()) add("DATE", date);
  if (!o.operation.empty()) add("OPERATION", o.operation);
  add("DATA_TYPE", o.floating_point ? "FLOATING_POINT" : "SHORT_INTEGER");
  if (!o.floating_point) add("INT_FULL_SCALE", std::to_string(o.int_full_scale));
  add("PTS_PER_FRAME", std::to_string(ppf));
  add("PTS_PER_GROUP", std::to_string(ppg));
  add("FRAMES", std::to_string(frames));
  if (frames * ppf != static_cast<long long>(n)) add("SAMPLES", std::to_string(n));
  add("HALF_FRAMES", o.extra.get("HALF_FRAMES").value_or("0"));
  add("REPEATS", o.extra.get("REPEATS").value_or("1"));
  for (Eigen::Index c = 0; c < channels; ++c) {
    const long long k = c + 1;
    const auto& info = th.info(c);
    add(channel_key("DESC", k), rpc3::quoted_if_spaced(info.name.empty() ? "CH" + std::to_string(k) : info.name));
    add(channel_key("UNITS", k), rpc3::quoted_if_spaced(info.unit));
    add(channel_key("SCALE", k), o.floating_point ? "1.0" : e_format(scales[static_cast<std::size_t>(c)], 6));
    std::string lower = "-1.0";
    std::string upper = "1.0";
    if (!o.limits.empty()) {
      lower = e_format(o.limits[static_cast<std::size_t>(c)].first, 6);
      upper = e_format(o.limits[static_cast<std::size_t>(c)].second, 6);
    } else {
      lower = o.extra.get(channel_key("LOWER_LIMIT", k)).value_or(lower);
      upper = o.extra.get(channel_key("UPPER_LIMIT", k)).value_or(upper);
    }
    add(channel_key("LOWER_LIMIT", k), lower);
    add(channel_key("UPPER_LIMIT", k), upper);
  }
  for (const auto& r : o.extra.records()) {
    if (!rpc3::is_writer_key(r.key)) add(r.key, r.value);
  }
  const std::size_t header_bytes = rpc3::finish_header(records);

  const std::size_t value_bytes = o.floating_point ? 4 : 2;
  const long long per_channel_last = o.short_last_group ? (frames - (groups - 1) * o.frames_per_group) * ppf : ppg;
  const std::size_t data_values =
      static_cast<std::size_t>(((groups - 1) * ppg + per_channel_last) * static_cast<long long>(channels));
  std::vector<std::uint8_t> out(header_bytes + data_values * value_bytes, 0);
  rpc3::store_records(records, out.data());

  const bool big = o.endian == Rpc3Endian::Big;
  std::uint8_t* p = out.data() + header_bytes;
  for (long long g = 0; g < groups; ++g) {
    const long long stored = g + 1 == groups ? per_channel_last : ppg;
    for (Eigen::Index c = 0; c < channels; ++c) {
      const double scale = scales[static_cast<std::size_t>(c)];
      for (long long i = 0; i < stored; ++i, p += value_bytes) {
        const long long s = g * ppg + i;
        double x = 0.0;
        if (s < n) {
          x = th(static_cast<Eigen::Index>(s), c);
        } else if (o.padding == Rpc3Padding::LastValue) {
          x = th(n - 1, c);
        }
        if (o.floating_point) {
          rpc3::store_f32(p, static_cast<float>(x), big);
        } else {
          const double q = std::clamp(std::nearbyint(x / scale), -ifs, ifs);
          rpc3::store_i16(p, static_cast<std::int16_t>(q), big);
        }
      }
    }
  }

  if (report != nullptr) {
    report->floating_point = o.floating_point;
    report->channels.clear();
    for (Eigen::Index c = 0; c < channels; ++c) {
      ChannelQuantization q;
      q.name = th.info(c).name;
      q.scale = scales[static_cast<std::size_t>(c)];
      double sum_sq = 0.0;
      for (Eigen::Index s = 0; s < n; ++s) {
        const double x = th(s, c);
        const double back = o.floating_point
                                ? static_cast<double>(static_cast<float>(x))
                                : std::clamp(std::nearbyint(x / q.scale), -ifs, ifs) * q.scale;
        q.max_abs_error = std::max(q.max_abs_error, std::fabs(back - x));
        sum_sq += x * x;
      }
      q.rms = std::sqrt(sum_sq / static_cast<double>(n));
      q.max_error_over_rms = q.rms > 0.0 ? q.max_abs_error / q.rms : 0.0;
      report->channels.push_back(q);
    }
  }
  return out;
}

QuantizationReport write_rpc3(const std::string& path, const signal::TimeHistory& history,
                              const Rpc3WriteOptions& options) {
  QuantizationReport report;
  const std::vector<std::uint8_t> bytes = encode_rpc3(history, options, &report);
  write_file_atomically(path, bytes);
  return report;
}

Rpc3WriteOptions options_like(const Rpc3File& file) {
  Rpc3WriteOptions o;
  o.floating_point = file.layout.data_type == Rpc3DataType::FloatingPoint;
  o.endian = file.layout.endian;
  o.time_type = file.layout.time_type == "DRIVE" ? Rpc3TimeType::Drive : Rpc3TimeType::Response;
  const long long ppf = file.layout.pts_per_frame;
  if (ppf >= 2 && ppf <= 16384 && (ppf & (ppf - 1)) == 0) {
    o.pts_per_frame = ppf;
    o.frames_per_group = std::max(1LL, file.layout.pts_per_group / ppf);
  }
  o.int_full_scale = static_cast<long long>(file.layout.int_full_scale);
  o.date = file.header.get("DATE").value_or("");
  o.operation = file.header.get("OPERATION").value_or("rigdrive");
  o.extra = file.header;
  return o;
}

QuantizationReport write_rpc3(const std::string& path, const Rpc3File& file) {
  return write_rpc3(path, file.history, options_like(file));
}

std::string format_quantization_report(const QuantizationReport& report) {
  std::ostringstream s;
  s << "quantization (" << (report.floating_point ? "FLOATING_POINT, float32" : "SHORT_INTEGER, int16 x SCALE")
    << "):\n";
  s << std::left << std::setw(4) << "ch" << std::setw(24) << "name" << std::right << std::setw(14) << "scale"
    << std::setw(14) << "max|error|" << std::setw(14) << "rms" << std::setw(14) << "max|err|/rms" << "\n";
  for (std::size_t i = 0; i < report.channels.size(); ++i) {
    const auto& c = report.channels[i];
    s << std::left << std::setw(4) << i + 1 << std::setw(24) << c.name << std::right << std::scientific
      << std::setprecision(4) << std::setw(14) << c.scale << std::setw(14) << c.max_abs_error << std::setw(14)
      << c.rms << std::setw(14) << c.max_error_over_rms << std::defaultfloat << "\n";
  }
  return s.str();
}

}  // namespace rigdrive::io
