// The streaming RPC III writer: a finished file reads back exactly, a partial file reads back as
// the recording up to the last flush (with our reader and with the independent numpy reader in
// rpc3_reference.py), also when the writing process is killed with SIGKILL mid-recording.

#include "io_test_support.hpp"
#include "rigdrive/io/file_error.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/io/rpc3_stream.hpp"

#include <gtest/gtest.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

namespace rigdrive::io {
namespace {

using test::ScratchDir;

constexpr double rate = 204.8;

std::vector<signal::ChannelInfo> channels(int n) {
  std::vector<signal::ChannelInfo> c;
  for (int i = 0; i < n; ++i) c.push_back({"CH " + std::to_string(i + 1), i % 2 == 0 ? "m" : "m/s^2"});
  return c;
}

// Sample i of channel c: distinct per sample and channel, so a shifted or mixed-up value shows.
double value(int c, long long i) { return 0.001 * static_cast<double>(i) * (c + 1) - 3.0 * c + std::sin(0.01 * static_cast<double>(i)); }
double as_stored(double x) { return static_cast<double>(static_cast<float>(x)); }

void append_samples(Rpc3StreamWriter& w, int n_channels, long long from, long long to) {
  std::vector<double> frame(static_cast<std::size_t>(n_channels));
  for (long long i = from; i < to; ++i) {
    for (int c = 0; c < n_channels; ++c) frame[static_cast<std::size_t>(c)] = value(c, i);
    w.append(frame);
  }
}

// The first `samples` samples of every channel are value(c, i) as float32 stores it.
void expect_values(const signal::TimeHistory& h, int n_channels, long long samples) {
  ASSERT_EQ(h.channels(), n_channels);
  ASSERT_EQ(h.samples(), samples);
  for (int c = 0; c < n_channels; ++c) {
    for (long long i = 0; i < samples; ++i) {
      ASSERT_EQ(h(static_cast<Eigen::Index>(i), c), as_stored(value(c, i))) << "channel " << c << " sample " << i;
    }
  }
}

// Our reader's view for the Python side (the format of test_rpc3_reference.cpp's dump).
void dump(const Rpc3File& f, const std::string& prefix) {
  std::ofstream t(prefix + ".txt", std::ios::binary);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", f.history.sample_rate());
  t << buf << "\n" << f.history.samples() << "\n" << f.history.channels() << "\n";
  for (Eigen::Index c = 0; c < f.history.channels(); ++c) t << f.history.info(c).name << "\t" << f.history.info(c).unit << "\n";
  std::ofstream b(prefix + ".bin", std::ios::binary);
  b.write(reinterpret_cast<const char*>(f.history.data().data()),
          static_cast<std::streamsize>(f.history.data().size() * static_cast<Eigen::Index>(sizeof(double))));
}

// rpc3_reference.py reads `path` to exactly the values of the dump; returns its output on failure.
::testing::AssertionResult numpy_reads_the_same(const std::string& path, const std::string& prefix) {
  dump(read_rpc3(path), prefix);
  const std::string cmd = std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                          "/rpc3_reference.py compare '" + path + "' '" + prefix + "' 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return ::testing::AssertionFailure() << "cannot run " << cmd;
  std::string log;
  std::array<char, 512> line{};
  while (std::fgets(line.data(), line.size(), p) != nullptr) log += line.data();
  const int status = ::pclose(p);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && log.find("same values") != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << log;
}

TEST(Rpc3Stream, FinishedFileReadsBackExactlyAndPartialIsGone) {
  ScratchDir dir;
  const std::string path = dir.file("rec.rsp");
  Rpc3StreamOptions o;
  o.extra.set("RIGDRIVE_LOST_TICKS", "unknown");
  Rpc3StreamWriter w(path, channels(3), rate, o);
  EXPECT_TRUE(std::filesystem::exists(path + partial_suffix));
  EXPECT_FALSE(std::filesystem::exists(path));
  append_samples(w, 3, 0, 300);
  w.flush();
  append_samples(w, 3, 300, 1000);  // crosses group boundaries: the reservation grows
  w.set_record("RIGDRIVE_LOST_TICKS", "7");
  w.close();
  EXPECT_TRUE(w.closed());
  EXPECT_FALSE(std::filesystem::exists(path + partial_suffix));
  const Rpc3File f = read_rpc3(path);
  expect_values(f.history, 3, 1000);
  EXPECT_EQ(f.history.sample_rate(), rate);
  EXPECT_EQ(f.history.info(1).name, "CH 2");
  EXPECT_EQ(f.history.info(1).unit, "m/s^2");
  EXPECT_EQ(f.header.get(partial_key), "NO");
  EXPECT_EQ(f.header.get("RIGDRIVE_LOST_TICKS"), "7");
  EXPECT_EQ(f.header.get("TIME_TYPE"), "RESPONSE");
  EXPECT_EQ(f.layout.frames, 4) << "1000 samples in frames of 256: the final file holds no reservation";
  EXPECT_TRUE(f.warnings.empty()) << f.warnings.front();
  EXPECT_TRUE(numpy_reads_the_same(path, dir.file("dump")));
}

TEST(Rpc3Stream, PartialFileReadsUpToTheLastFlushAtEveryStage) {
  ScratchDir dir;
  const std::string path = dir.file("rec.rsp");
  Rpc3StreamOptions o;
  o.pts_per_frame = 64;
  o.frames_per_group = 2;
  o.reserve_samples = 200;
  Rpc3StreamWriter w(path, channels(2), rate, o);
  {
    const Rpc3File f = read_rpc3(w.partial_path());
    EXPECT_EQ(f.history.samples(), 0) << "a partial file is readable from the start";
    EXPECT_EQ(f.header.get(partial_key), "YES");
  }
  long long written = 0;
  // Flushes inside a group, on a group boundary, twice in a row, past the reservation (growth).
  for (long long upto : {5LL, 128LL, 192LL, 250LL, 700LL, 1031LL}) {
    append_samples(w, 2, written, upto);
    w.flush();
    if (upto == 192) w.flush();
    append_samples(w, 2, upto, upto + 17);  // appended but not flushed: must not show
    written = upto + 17;
    const Rpc3File f = read_rpc3(w.partial_path());
    expect_values(f.history, 2, upto);
    EXPECT_EQ(w.flushed_samples(), upto);
    EXPECT_EQ(w.samples(), written);
  }
  EXPECT_TRUE(numpy_reads_the_same(w.partial_path(), dir.file("dump")));
}

TEST(Rpc3Stream, DestroyedWithoutCloseLeavesThePartialFile) {
  ScratchDir dir;
  const std::string path = dir.file("rec.rsp");
  {
    Rpc3StreamWriter w(path, channels(1), rate);
    append_samples(w, 1, 0, 400);
    w.flush();
    append_samples(w, 1, 400, 450);
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  const Rpc3File f = read_rpc3(path + partial_suffix);
  expect_values(f.history, 1, 400);
  EXPECT_EQ(f.header.get(partial_key), "YES");
}

// The real crash: a child process records and reports each flush on a pipe; the parent kills it
// with SIGKILL while it keeps appending, then reads what the child left.
TEST(Rpc3Stream, KilledWriterLeavesAReadablePartialFile) {
  ScratchDir dir;
  const std::string path = dir.file("killed.rsp");
  int pipe_fd[2];
  ASSERT_EQ(::pipe(pipe_fd), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fd[0]);
    try {
      Rpc3StreamOptions o;
      o.reserve_samples = 1000;  // small: the child grows the file several times before it dies
      Rpc3StreamWriter w(path, channels(4), rate, o);
      for (long long i = 0;; i += 97) {
        append_samples(w, 4, i, i + 97);
        if ((i / 97) % 3 == 0) {
          w.flush();
          const long long n = w.flushed_samples();
          if (::write(pipe_fd[1], &n, sizeof n) != static_cast<ssize_t>(sizeof n)) ::_exit(3);
        }
      }
    } catch (...) {
      ::_exit(2);
    }
  }
  ::close(pipe_fd[1]);
  long long reported = 0;
  long long n = 0;
  while (reported < 20000 && ::read(pipe_fd[0], &n, sizeof n) == static_cast<ssize_t>(sizeof n)) reported = n;
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ::close(pipe_fd[0]);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the child ended on its own, status " << status;
  ASSERT_GE(reported, 20000);

  EXPECT_FALSE(std::filesystem::exists(path)) << "a killed recording never looks finished";
  const Rpc3File f = read_rpc3(path + partial_suffix);
  EXPECT_EQ(f.header.get(partial_key), "YES");
  const long long got = f.history.samples();
  EXPECT_GE(got, reported) << "everything flushed before the last report is there";
  expect_values(f.history, 4, got);
  EXPECT_TRUE(numpy_reads_the_same(path + partial_suffix, dir.file("dump")));
}

TEST(Rpc3Stream, BadInputIsRefusedWithWhatAndWhere) {
  ScratchDir dir;
  const std::string path = dir.file("bad.rsp");
  EXPECT_THROW(Rpc3StreamWriter(path, {}, rate), std::invalid_argument);
  EXPECT_THROW(Rpc3StreamWriter(path, channels(1), 0.0), std::invalid_argument);
  Rpc3StreamOptions odd;
  odd.pts_per_frame = 100;
  EXPECT_THROW(Rpc3StreamWriter(path, channels(1), rate, odd), std::invalid_argument);
  Rpc3StreamOptions own;
  own.extra.set("SAMPLES", "3");
  EXPECT_THROW(Rpc3StreamWriter(path, channels(1), rate, own), std::invalid_argument);
  // The keys the whole-file writer owns are the stream's too: INT_FULL_SCALE would claim an integer
  // scaling a FLOATING_POINT recording does not have.
  Rpc3StreamOptions scaled;
  scaled.extra.set("INT_FULL_SCALE", "32767");
  EXPECT_THROW(Rpc3StreamWriter(path, channels(1), rate, scaled), std::invalid_argument);
  Rpc3StreamOptions partial;
  partial.extra.set(partial_key, "NO");
  EXPECT_THROW(Rpc3StreamWriter(path, channels(1), rate, partial), std::invalid_argument);
  EXPECT_THROW(Rpc3StreamWriter(dir.file("no/such/dir/x.rsp"), channels(1), rate), FileError);

  Rpc3StreamWriter w(path, channels(2), rate);
  append_samples(w, 2, 0, 10);
  const std::vector<double> short_frame{1.0};
  EXPECT_THROW(w.append(short_frame), std::invalid_argument);
  const std::vector<double> nan_frame{1.0, std::nan("")};
  try {
    w.append(nan_frame);
    ADD_FAILURE() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("channel 2 (CH 2)"), std::string::npos) << m;
    EXPECT_NE(m.find("sample 10"), std::string::npos) << m;
  }
  EXPECT_THROW(w.set_record("NOT_RESERVED", "1"), std::invalid_argument);
  w.close();
  expect_values(read_rpc3(path).history, 2, 10);
}

}  // namespace
}  // namespace rigdrive::io
