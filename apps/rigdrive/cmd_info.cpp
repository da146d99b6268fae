// rigdrive info FILE [--header]: what an RPC III or CSV time history holds: the header summary
// and, per channel, name, unit, min, max, mean and RMS.

#include "command.hpp"

#include "rigdrive/io/csv.hpp"
#include "rigdrive/io/rpc3.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

namespace {

struct InfoArgs {
  std::string file;
  bool all_records = false;
};

bool is_csv(const std::string& path) {
  return path.size() >= 4 && (path.compare(path.size() - 4, 4, ".csv") == 0 || path.compare(path.size() - 4, 4, ".CSV") == 0);
}

// Statistics of the finite samples; NaN and Inf (a FLOATING_POINT file or a CSV can hold them)
// are counted and located below the table, never folded silently into a mean of nan.
void print_channels(const rigdrive::signal::TimeHistory& th) {
  std::printf("%-4s %-24s %-10s %14s %14s %14s %14s\n", "ch", "name", "unit", "min", "max", "mean", "rms");
  std::string bad;
  for (Eigen::Index c = 0; c < th.channels(); ++c) {
    const auto x = th.channel(c);
    double lo = INFINITY, hi = -INFINITY, sum = 0.0, squares = 0.0;
    long long finite = 0, nans = 0, infs = 0, first = -1;
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      const double v = x[k];
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        sum += v;
        squares += v * v;
        ++finite;
        continue;
      }
      if (first < 0) first = static_cast<long long>(k);
      ++(std::isnan(v) ? nans : infs);
    }
    const double n = static_cast<double>(finite);
    std::printf("%-4lld %-24s %-10s %14.6g %14.6g %14.6g %14.6g\n", static_cast<long long>(c + 1),
                th.info(c).name.c_str(), th.info(c).unit.c_str(), finite ? lo : NAN, finite ? hi : NAN,
                finite ? sum / n : NAN, finite ? std::sqrt(squares / n) : NAN);
    if (first >= 0) {
      char line[256];
      std::snprintf(line, sizeof line,
                    "not finite  channel %lld: %lld NaN and %lld Inf samples (statistics above are of the %lld finite "
                    "ones), the first at sample %lld (%.6g s)\n",
                    static_cast<long long>(c + 1), nans, infs, finite, first, static_cast<double>(first) / th.sample_rate());
      bad += line;
    }
  }
  std::fputs(bad.c_str(), stdout);
}

int run_info(const InfoArgs& a) {
  using namespace rigdrive::io;
  if (is_csv(a.file)) {
    const auto th = read_csv(a.file);
    std::printf("file        %s\nformat      CSV\nchannels    %lld\nsamples     %lld\nrate        %.9g Hz\nduration    %.6g s\n",
                a.file.c_str(), static_cast<long long>(th.channels()), static_cast<long long>(th.samples()),
                th.sample_rate(), th.duration());
    print_channels(th);
    return 0;
  }
  const Rpc3File f = read_rpc3(a.file);
  const auto& L = f.layout;
  const auto& th = f.history;
  std::printf("file        %s\n", a.file.c_str());
  std::printf("format      %s (%s-endian), %s\n", L.format.c_str(), L.endian == Rpc3Endian::Big ? "big" : "little",
              L.data_type == Rpc3DataType::ShortInteger ? "SHORT_INTEGER" : "FLOATING_POINT");
  std::printf("time type   %s\n", L.time_type.empty() ? "(none)" : L.time_type.c_str());
  std::printf("channels    %lld\n", static_cast<long long>(th.channels()));
  std::printf("samples     %lld (FRAMES %lld x PTS_PER_FRAME %lld; PTS_PER_GROUP %lld, %lld groups%s)\n",
              static_cast<long long>(th.samples()), L.frames, L.pts_per_frame, L.pts_per_group, L.groups,
              L.last_group_short ? ", last one short" : "");
  std::printf("rate        %.9g Hz (DELTA_T %s s)\n", th.sample_rate(), f.header.get("DELTA_T").value_or("?").c_str());
  std::printf("duration    %.6g s\n", th.duration());
  std::printf("header      %zu records in %lld blocks\n", f.header.size(), L.header_blocks);
  for (const auto& w : f.warnings) std::printf("warning     %s\n", w.c_str());
  print_channels(th);
  if (a.all_records) {
    std::printf("\nheader records:\n");
    for (const auto& r : f.header.records()) std::printf("  %-32s %s\n", r.key.c_str(), r.value.c_str());
  }
  return 0;
}

rigdrive::cli::Runner setup_info(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  app.add_option("FILE", args->file, "RPC III (.drv, .rsp, .tim) or CSV file")->required();
  app.add_flag("--header", args->all_records, "also list every header record");
  return [args] { return run_info(*args); };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("info", "Summarize an RPC III or CSV time history: header and per-channel statistics", setup_info);
