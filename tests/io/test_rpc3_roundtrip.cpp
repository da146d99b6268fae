// Round trips through the writer and the reader for every layout variant: little/big endian,
// int16/float32, last group padded with zeros or the last value or cut short, FRAMES not a
// multiple of the frames per group, a last frame that is only partly used, odd channel counts,
// and extra header keys kept.

#include "io_test_support.hpp"
#include "rigdrive/io/file_error.hpp"
#include "rigdrive/io/rpc3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <tuple>

namespace rigdrive::io {
namespace {

using test::ScratchDir;
using test::test_history;

struct Variant {
  Rpc3Endian endian;
  bool floating_point;
  Rpc3Padding padding;
  bool short_last_group;
  Eigen::Index channels;
  Eigen::Index samples;
};

std::string describe(const Variant& v) {
  return std::string(v.endian == Rpc3Endian::Big ? "big" : "little") + (v.floating_point ? "_float" : "_int16") +
         (v.padding == Rpc3Padding::Zeros ? "_zeros" : "_lastvalue") + (v.short_last_group ? "_short" : "_padded") +
         "_" + std::to_string(v.channels) + "ch_" + std::to_string(v.samples);
}

// Raw value at (group, channel, index in group) of a file written with `o`, decoded by hand.
// `stride` is the values per channel in that group (PTS_PER_GROUP, or fewer in a short last group).
double raw_value(const std::vector<std::uint8_t>& bytes, const Rpc3File& f, long long group, long long stride,
                 long long channel, long long index) {
  const auto& L = f.layout;
  const std::size_t vb = L.data_type == Rpc3DataType::ShortInteger ? 2 : 4;
  const std::size_t off = static_cast<std::size_t>(L.header_blocks) * 512 +
                          static_cast<std::size_t>(group * L.channels * L.pts_per_group + channel * stride + index) * vb;
  const std::uint8_t* p = bytes.data() + off;
  const bool big = L.endian == Rpc3Endian::Big;
  if (vb == 2) {
    const auto u = static_cast<std::uint16_t>(big ? (p[0] << 8) | p[1] : (p[1] << 8) | p[0]);
    return static_cast<double>(static_cast<std::int16_t>(u));
  }
  std::uint32_t u = 0;
  for (int i = 0; i < 4; ++i) u = (u << 8) | p[big ? i : 3 - i];
  float x = 0;
  std::memcpy(&x, &u, 4);
  return static_cast<double>(x);
}

class Rpc3RoundTrip : public ::testing::TestWithParam<Variant> {};

TEST_P(Rpc3RoundTrip, ReadsBackWhatWasWritten) {
  const Variant v = GetParam();
  const signal::TimeHistory th = test_history(v.channels, v.samples, 204.8);
  Rpc3WriteOptions o;
  o.endian = v.endian;
  o.floating_point = v.floating_point;
  o.padding = v.padding;
  o.short_last_group = v.short_last_group;
  o.pts_per_frame = 256;
  o.frames_per_group = 4;
  o.date = "";
  QuantizationReport report;
  const std::vector<std::uint8_t> bytes = encode_rpc3(th, o, &report);
  const Rpc3File f = read_rpc3_from_memory(bytes, describe(v));

  EXPECT_EQ(f.layout.endian, v.endian);
  EXPECT_EQ(f.layout.data_type, v.floating_point ? Rpc3DataType::FloatingPoint : Rpc3DataType::ShortInteger);
  EXPECT_EQ(f.layout.last_group_short, v.short_last_group && (f.layout.frames % 4 != 0));
  EXPECT_EQ(f.layout.frames, (v.samples + 255) / 256);
  EXPECT_EQ(f.header.contains("SAMPLES"), v.samples % 256 != 0);
  ASSERT_EQ(f.history.samples(), th.samples());
  ASSERT_EQ(f.history.channels(), th.channels());
  EXPECT_EQ(f.history.sample_rate(), 204.8);  // DELTA_T written exactly enough to read back 204.8
  EXPECT_EQ(f.layout.time_type, "DRIVE");
  ASSERT_EQ(report.channels.size(), static_cast<std::size_t>(v.channels));
  for (Eigen::Index c = 0; c < th.channels(); ++c) {
    EXPECT_EQ(f.history.info(c).name, th.info(c).name);
    EXPECT_EQ(f.history.info(c).unit, th.info(c).unit);
    const auto& q = report.channels[static_cast<std::size_t>(c)];
    const double err = (f.history.channel(c) - th.channel(c)).cwiseAbs().maxCoeff();
    // The report states exactly the error a reader sees.
    EXPECT_DOUBLE_EQ(err, q.max_abs_error) << "channel " << c + 1;
    if (v.floating_point) {
      for (Eigen::Index i = 0; i < th.samples(); ++i) {
        ASSERT_EQ(f.history(i, c), static_cast<double>(static_cast<float>(th(i, c))));
      }
    } else {
      // Rounding to the nearest step: at most half a step off, and no clipping anywhere.
      const double peak = th.channel(c).cwiseAbs().maxCoeff();
      EXPECT_LE(err, 0.5 * q.scale * (1 + 1e-9)) << "channel " << c + 1;
      EXPECT_LE(peak / q.scale, 32752.0);
      if (peak > 0.0) {
        EXPECT_GE(peak / q.scale, 32752.0 * (1 - 1e-5)) << "full scale is used";
      }
      EXPECT_DOUBLE_EQ(f.scales[static_cast<std::size_t>(c)], q.scale);
    }
  }

  // The padding is what was asked for.
  const long long n = v.samples;
  const long long last_group = f.layout.groups - 1;
  const long long stored_last = f.layout.last_group_short ? (f.layout.frames - last_group * 4) * 256 : 1024;
  const long long used_last = n - last_group * 1024;
  if (used_last < stored_last) {
    for (long long c = 0; c < v.channels; ++c) {
      const double pad = raw_value(bytes, f, last_group, stored_last, c, stored_last - 1);
      const double last = raw_value(bytes, f, last_group, stored_last, c, used_last - 1);
      EXPECT_EQ(pad, v.padding == Rpc3Padding::Zeros ? 0.0 : last) << "channel " << c + 1;
    }
  }
}

std::vector<Variant> all_variants() {
  std::vector<Variant> out;
  for (auto endian : {Rpc3Endian::Little, Rpc3Endian::Big}) {
    for (bool fp : {false, true}) {
      for (auto pad : {Rpc3Padding::LastValue, Rpc3Padding::Zeros}) {
        for (bool cut : {false, true}) {
          // 6 frames in groups of 4 with a partly used last frame; 5 whole frames; one group exactly.
          out.push_back({endian, fp, pad, cut, 3, 5 * 256 + 37});
          out.push_back({endian, fp, pad, cut, 5, 5 * 256});
          out.push_back({endian, fp, pad, cut, 1, 4 * 256});
        }
      }
    }
  }
  out.push_back({Rpc3Endian::Little, false, Rpc3Padding::LastValue, false, 7, 1});
  out.push_back({Rpc3Endian::Big, false, Rpc3Padding::Zeros, false, 9, 3000});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Variants, Rpc3RoundTrip, ::testing::ValuesIn(all_variants()),
                         [](const ::testing::TestParamInfo<Variant>& i) { return describe(i.param); });

TEST(Rpc3Write, AllZeroChannelAndNegativePeak) {
  Eigen::MatrixXd data(1000, 2);
  data.col(0).setZero();
  data.col(1).setLinSpaced(1000, -5.0, 3.0);  // the peak magnitude is negative
  const signal::TimeHistory th(signal::numbered_channels(2, "mm"), 100.0, data);
  QuantizationReport report;
  const Rpc3File f = read_rpc3_from_memory(encode_rpc3(th, {}, &report));
  EXPECT_GT(f.scales[0], 0.0);
  EXPECT_EQ(f.history.channel(0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(report.channels[0].max_abs_error, 0.0);
  EXPECT_EQ(report.channels[0].max_error_over_rms, 0.0);
  EXPECT_NEAR(f.history(0, 1), -5.0, 0.5 * f.scales[1]);
  EXPECT_NEAR(f.history(999, 1), 3.0, 0.5 * f.scales[1]);
  EXPECT_GT(report.channels[1].max_error_over_rms, 0.0);
  EXPECT_LT(report.channels[1].max_error_over_rms, 1e-4);  // int16 costs about -90 dB here
  EXPECT_NE(format_quantization_report(report).find("max|err|/rms"), std::string::npos);
}

TEST(Rpc3Write, DescriptionsWithSpacesAndResponseType) {
  std::vector<signal::ChannelInfo> infos = {{"Left front spindle Z", "m"}};
  const signal::TimeHistory th(infos, 512.0, Eigen::MatrixXd::Constant(10, 1, 0.25));
  Rpc3WriteOptions o;
  o.time_type = Rpc3TimeType::Response;
  const Rpc3File f = read_rpc3_from_memory(encode_rpc3(th, o));
  EXPECT_EQ(f.header.get("DESC.CHAN_1"), "\"Left front spindle Z\"");
  EXPECT_EQ(f.history.info(0).name, "Left front spindle Z");
  EXPECT_EQ(f.layout.time_type, "RESPONSE");
  EXPECT_EQ(f.history.samples(), 10);
}

TEST(Rpc3Write, RejectsUnwritableInput) {
  signal::TimeHistory th = test_history(2, 100);
  th(50, 1) = std::nan("");
  EXPECT_THROW(encode_rpc3(th, {}), std::invalid_argument);
  th(50, 1) = 0.0;
  th.info(0).name = std::string(120, 'x');
  EXPECT_THROW(encode_rpc3(th, {}), std::invalid_argument);
  th.info(0).name = "ok";
  Rpc3WriteOptions o;
  o.pts_per_frame = 1000;  // not a power of two
  EXPECT_THROW(encode_rpc3(th, o), std::invalid_argument);
  o = {};
  o.extra.append("A_KEY_THAT_IS_FAR_TOO_LONG_FOR_RPC", "1");
  EXPECT_THROW(encode_rpc3(th, o), std::invalid_argument);
}

TEST(Rpc3Write, KeepsEveryForeignKeyOfTheNcodeFile) {
  ScratchDir dir;
  const Rpc3File in = read_rpc3(std::string(RIGDRIVE_TEST_DATA_DIR) + "/rpc3/ncode-5ch-250hz.rsp");
  const std::string out_path = dir.file("copy.rsp");
  const QuantizationReport report = write_rpc3(out_path, in);
  const Rpc3File out = read_rpc3(out_path);
  // Every record the writer does not compute comes back, with its value, in its order.
  std::vector<Rpc3Record> foreign_in, foreign_out;
  for (const auto& r : in.header.records()) {
    if (r.key.find(".CHAN_") == std::string::npos && r.key != "NUM_PARAMS" && r.key != "NUM_HEADER_BLOCKS" &&
        r.key != "FORMAT" && r.key != "DATE" && r.key != "OPERATION" && r.key != "REPEATS" && r.key != "HALF_FRAMES") {
      foreign_in.push_back(r);
    }
  }
  for (const auto& r : foreign_in) {
    const auto v = out.header.get(r.key);
    ASSERT_TRUE(v.has_value()) << r.key;
    EXPECT_EQ(*v, r.value) << r.key;
  }
  for (const char* k : {"NCODE_STAT1_CHAN_1", "NCODE_STAT2_CHAN_5", "MAP.CHAN_3", "PART.NCHAN_1", "BYPASS_FILTER"}) {
    EXPECT_EQ(out.header.get(k), in.header.get(k)) << k;
  }
  EXPECT_EQ(out.header.get("DATE"), in.header.get("DATE"));
  EXPECT_EQ(out.header.get("OPERATION"), in.header.get("OPERATION"));
  EXPECT_EQ(out.header.get("REPEATS"), "0");
  EXPECT_EQ(out.layout.time_type, "RESPONSE");
  EXPECT_EQ(out.layout.pts_per_group, 2048);
  EXPECT_EQ(out.layout.endian, Rpc3Endian::Little);
  for (int c = 0; c < 5; ++c) {
    EXPECT_EQ(out.history.info(c).name, in.history.info(c).name);
    EXPECT_EQ(out.upper_limits[static_cast<std::size_t>(c)], 1.0);
    EXPECT_LE((out.history.channel(c) - in.history.channel(c)).cwiseAbs().maxCoeff(),
              0.5 * report.channels[static_cast<std::size_t>(c)].scale * (1 + 1e-9));
  }
}

TEST(Rpc3Write, AtomicReplaceLeavesNoTemporaryAndKeepsOldFileOnFailure) {
  ScratchDir dir;
  const std::string path = dir.file("drive.drv");
  write_rpc3(path, test_history(2, 300));
  const auto first_size = std::filesystem::file_size(path);
  write_rpc3(path, test_history(4, 5000));
  EXPECT_GT(std::filesystem::file_size(path), first_size);
  signal::TimeHistory bad = test_history(2, 300);
  bad(3, 0) = INFINITY;
  EXPECT_THROW(write_rpc3(path, bad), std::invalid_argument);
  EXPECT_EQ(read_rpc3(path).history.channels(), 4);  // the old file is untouched
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1);
  try {
    write_rpc3(dir.file("no/such/dir/x.drv"), test_history(1, 10));
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/dir/x.drv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rigdrive::io
