// CSV import and export: exact round trip, the rate from the time column or given, and clear
// errors naming line and column.

#include "io_test_support.hpp"
#include "rigdrive/io/csv.hpp"
#include "rigdrive/io/file_error.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace rigdrive::io {
namespace {

std::string error_of(std::string_view text, const CsvReadOptions& o = {}) {
  try {
    parse_csv(text, "in.csv", o);
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), "in.csv");
    return e.what();
  }
  return "";
}

TEST(Csv, RoundTripIsExact) {
  test::ScratchDir dir;
  const signal::TimeHistory th = test::test_history(3, 777, 204.8);
  write_csv(dir.file("a.csv"), th);
  const signal::TimeHistory back = read_csv(dir.file("a.csv"));
  ASSERT_EQ(back.samples(), 777);
  ASSERT_EQ(back.channels(), 3);
  EXPECT_NEAR(back.sample_rate(), 204.8, 1e-9);
  EXPECT_EQ(back.data(), th.data());
  EXPECT_EQ(back.info(1).name, "CH_2");
  EXPECT_EQ(back.info(1).unit, "m/s^2");
}

TEST(Csv, HeaderFormatAndUnits) {
  std::vector<signal::ChannelInfo> infos = {{"LF_Z", "m"}, {"RF_Z", "m"}, {"FLAG", ""}};
  const signal::TimeHistory th(infos, 2.0, Eigen::MatrixXd::Zero(2, 3));
  EXPECT_EQ(format_csv(th), "time_s,LF_Z [m],RF_Z [m],FLAG\n0,0,0,0\n0.5,0,0,0\n");
  signal::TimeHistory bad(std::vector<signal::ChannelInfo>{{"a,b", ""}}, 1.0, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_THROW(format_csv(bad), std::invalid_argument);
}

TEST(Csv, RateFromTimeColumnOrGiven) {
  const std::string text = "# a comment\r\ntime [ms], A [N]\r\n10, 1\r\n15,2\r\n\r\n20,3e0\r\n";
  const auto th = parse_csv(text, "x.csv");
  EXPECT_DOUBLE_EQ(th.sample_rate(), 200.0);
  EXPECT_EQ(th.info(0).name, "A");
  EXPECT_EQ(th.info(0).unit, "N");
  EXPECT_EQ(th(2, 0), 3.0);
  CsvReadOptions o;
  o.sample_rate_hz = 1000.0;
  EXPECT_DOUBLE_EQ(parse_csv(text, "x.csv", o).sample_rate(), 1000.0);
  // No time column: every column is a channel, the rate must be given.
  const auto no_time = parse_csv("A,B\n1,2\n3,4\n", "x.csv", o);
  EXPECT_EQ(no_time.channels(), 2);
  EXPECT_EQ(no_time(1, 1), 4.0);
  EXPECT_NE(error_of("A,B\n1,2\n").find("no sample rate"), std::string::npos);
  // Spreadsheet rounding of the time column (1/204.8 s steps printed to four decimals) is
  // tolerated, and over many rows the rate comes out right.
  std::string sheet = "time_s,A\n";
  for (int i = 0; i < 1000; ++i) {
    char row[64];
    std::snprintf(row, sizeof row, "%.4f,%d\n", i / 204.8, i);
    sheet += row;
  }
  EXPECT_NEAR(parse_csv(sheet, "x.csv").sample_rate(), 204.8, 0.01);
}

TEST(Csv, ErrorsNameLineAndColumn) {
  std::string e = error_of("time_s,A,B\n0,1,2\n0.1,1,oops\n");
  EXPECT_NE(e.find("in.csv: line 3: column 3 ('B'): 'oops' is not a finite number"), std::string::npos) << e;
  e = error_of("time_s,A,B\n0,1,2\n0.1,1\n");
  EXPECT_NE(e.find("line 3: 2 fields, the header has 3"), std::string::npos) << e;
  e = error_of("time_s,A\n0,1\n0.1,nan\n");
  EXPECT_NE(e.find("line 3: column 2 ('A')"), std::string::npos) << e;
  e = error_of("time_s,A\n0,1\n0.1,1\n0.5,1\n0.6,1\n");
  EXPECT_NE(e.find("uniform"), std::string::npos) << e;
  e = error_of("time_s,A\n");
  EXPECT_NE(e.find("no data rows"), std::string::npos) << e;
  e = error_of("");
  EXPECT_NE(e.find("no header"), std::string::npos) << e;
  e = error_of("time_s,,B\n0,1,2\n");
  EXPECT_NE(e.find("line 1: column 2 has an empty name"), std::string::npos) << e;
}

}  // namespace
}  // namespace rigdrive::io
