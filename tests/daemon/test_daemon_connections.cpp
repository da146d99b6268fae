// What clients cannot do to rigdrived: leak a thread or memory per connection, open more than
// max_clients at once, make it allocate a drive's announced size, hold the play slot by not
// reading, or take its socket over (nor make it delete what is not its socket).

#include "daemon_fixture.hpp"

#include "rigdrive/daemon/control_server.hpp"
#include "rigdrive/daemon/play_job.hpp"
#include "rigdrive/link/control_client.hpp"

#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <future>
#include <thread>

using namespace rigdrive;

namespace {

// A field of /proc/self/status ("Threads", "VmRSS") or /proc/self/smaps_rollup ("Locked": the
// resident pages of locked mappings; status's VmLck also counts address space merely reserved,
// such as a new malloc arena's 64 MB, of which nothing is resident), in kB or as a count.
long proc_status(const std::string& key, const char* file = "/proc/self/status") {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  }
  return -1;
}

int connect_to(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// The daemon's control threads are gone (joined) once it counts no client.
void wait_for_no_clients(const daemon::Daemon& d) {
  for (int i = 0; i < 300 && d.control_clients() > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the accept loop reaps within 200 ms
}

// A drive of `seconds` at 2048 Hz (the 204.8 Hz test drive, interpolated): its play window is
// larger than a socket buffer (6 s: 12288 samples x 6 channels x 4 bytes).
std::vector<std::uint8_t> drive_at_2048(double seconds) {
  signal::TimeHistory slow = test::smooth_drive(seconds);
  signal::TimeHistory fast({{"LEFT_Z", "m"}, {"RIGHT_Z", "m"}}, 2048.0, slow.samples() * 10);
  for (Eigen::Index k = 0; k < fast.samples(); ++k) {
    const double x = static_cast<double>(k) / 10.0;
    const auto i = std::min<Eigen::Index>(static_cast<Eigen::Index>(x), slow.samples() - 2);
    const double f = x - static_cast<double>(i);
    for (Eigen::Index c = 0; c < 2; ++c) fast(k, c) = (1 - f) * slow(i, c) + f * slow(i + 1, c);
  }
  return test::drive_bytes(fast);
}

daemon::DaemonOptions fast_rig(const std::string& tag) {
  daemon::DaemonOptions o = test::daemon_options(tag);
  o.send_stall_limit = std::chrono::milliseconds(500);
  o.rig.sample_rate_hz = 2048.0;
  o.rig.bit_rate = 4e6;  // the bus-load check: the in-process bus has no bit rate of its own
  return o;
}

}  // namespace

TEST(DaemonConnections, TenThousandConnectionsLeaveThreadsAndMemoryFlat) {
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer reserves terabytes of shadow memory and keeps freed blocks in quarantine:
  // mlockall cannot lock it and RSS grows by design, so locked memory and RSS say nothing here.
  GTEST_SKIP() << "not under AddressSanitizer (locked memory and RSS are the sanitizer's); the plain build runs it";
#endif
  daemon::DaemonOptions o = test::daemon_options("many");
  o.lock_memory = true;  // every new thread stack is then locked memory: a leak shows at once
  daemon::Daemon d(o);
  d.start();
  const auto status_once = [&] {
    const std::string s = link::ControlClient(d.socket_path()).request("status");
    ASSERT_EQ(s.rfind("status state=IDLE", 0), 0U) << s;
  };
  for (int i = 0; i < 200; ++i) status_once();
  wait_for_no_clients(d);
  const char* const rollup = "/proc/self/smaps_rollup";
  const long threads = proc_status("Threads"), rss = proc_status("VmRSS"), locked = proc_status("Locked", rollup);
  ASSERT_GT(locked, 0) << "memory is locked";
  for (int i = 0; i < 10000; ++i) status_once();
  wait_for_no_clients(d);
  EXPECT_EQ(proc_status("Threads"), threads);
  // One leaked 512 KiB stack per 100 connections would already be 50 MB.
  EXPECT_LT(proc_status("VmRSS") - rss, 8 * 1024) << "kB";
  EXPECT_LT(proc_status("Locked", rollup) - locked, 8 * 1024) << "kB";
}

TEST(DaemonConnections, AtMostMaxClientsAtOnceAndTheNextOneIsToldWhy) {
  daemon::DaemonOptions o = test::daemon_options("bounded");
  o.max_clients = 4;
  daemon::Daemon d(o);
  d.start();
  std::vector<std::unique_ptr<link::ControlClient>> open;
  for (int i = 0; i < 4; ++i) {
    open.push_back(std::make_unique<link::ControlClient>(d.socket_path()));
    EXPECT_EQ(open.back()->request("status").rfind("status", 0), 0U);  // admitted and served
  }
  const std::string refused = link::ControlClient(d.socket_path()).request("status");
  EXPECT_EQ(refused.rfind("refused 4 control connections are open", 0), 0U) << refused;
  open.pop_back();
  wait_for_no_clients(d);  // returns once the hung-up one is reaped (the other three stay)
  EXPECT_EQ(link::ControlClient(d.socket_path()).request("status").rfind("status", 0), 0U);
  for (auto& c : open) EXPECT_EQ(c->request("status").rfind("status", 0), 0U) << "the open ones are still served";
}

TEST(DaemonConnections, AnOversizedPlayIsRefusedBeforeItsBytesWithTheLimitNamed) {
  daemon::Daemon d(test::daemon_options("huge"));
  d.start();
  const int fd = connect_to(d.socket_path());
  ASSERT_GE(fd, 0);
  const std::string line = "play 1000000000\n";  // announced, never sent
  ASSERT_EQ(::send(fd, line.data(), line.size(), MSG_NOSIGNAL), static_cast<ssize_t>(line.size()));
  link::LineChannel ch(fd);
  const auto reply = ch.read_line();
  ASSERT_TRUE(reply);
  const std::size_t limit = daemon::max_drive_bytes(test::daemon_options("huge").rig);
  EXPECT_EQ(*reply, "refused the drive is 1000000000 bytes, more than this rig takes (" + std::to_string(limit) +
                        " bytes: playback.max_drive_s = 14400 s at 204.8 Hz)");
  EXPECT_FALSE(ch.read_line()) << "the connection ends: the bytes after the line cannot be read as lines";
  // The limit: 4 h of the 2 actuators and 2 responses (+2) as 4-byte values, plus padding.
  const double samples = std::ceil(14400.0 * 204.8) + 4096.0;
  EXPECT_EQ(limit, static_cast<std::size_t>(256.0 * 1024.0 + 6.0 * samples * 4.0));
  EXPECT_EQ(link::ControlClient(d.socket_path()).request("status").rfind("status state=IDLE", 0), 0U);
}

TEST(DaemonConnections, AClientThatStopsReadingDoesNotHoldThePlaySlot) {
  daemon::Daemon d(fast_rig("slow"));
  d.start();
  // A client that sends its play and never reads a byte of the answer.
  const std::vector<std::uint8_t> bytes = drive_at_2048(6.0);
  const int fd = connect_to(d.socket_path());
  ASSERT_GE(fd, 0);
  const std::string line = "play " + std::to_string(bytes.size()) + "\n";
  ASSERT_EQ(::send(fd, line.data(), line.size(), MSG_NOSIGNAL), static_cast<ssize_t>(line.size()));
  ASSERT_EQ(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL), static_cast<ssize_t>(bytes.size()));
  // Wait until that play is over (status back to IDLE after having played).
  bool played = false;
  for (int i = 0; i < 1500; ++i) {
    const std::string s = link::ControlClient(d.socket_path()).request("status");
    if (s.find("state=PLAYING") != std::string::npos) played = true;
    if (played && s.find("state=IDLE") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(played);
  // The next play is taken at once, while the first client still reads nothing.
  // (The slot frees when the first play's recording is complete, a few ticks after IDLE shows.)
  link::ControlClient::PlayResult r;
  for (int i = 0; i < 50; ++i) {
    r = link::ControlClient(d.socket_path()).play(drive_at_2048(0.5));
    if (r.reply != "refused another drive is playing") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(r.reply.rfind("done ok", 0), 0U) << r.reply;
  // The first client gets what fitted in its socket (progress lines, perhaps the start of the
  // result), then the end: the daemon gave up on it (send stall limit) instead of waiting.
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  std::string got;
  char buf[65536];
  ssize_t n = 0;
  while ((n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT)) > 0) got.append(buf, static_cast<std::size_t>(n));
  EXPECT_EQ(n, 0) << "the daemon hung up (errno " << errno << ")";
  EXPECT_EQ(got.rfind("progress ", 0), 0U) << got.substr(0, 100);
  const auto at = got.find("\nfile ");
  if (at != std::string::npos) {
    const std::size_t announced = std::stoul(got.substr(at + 6));
    const std::size_t blob_start = got.find('\n', at + 1) + 1;
    EXPECT_LT(got.size() - blob_start, announced) << "the whole recording fitted: nothing stalled";
  }
  ::close(fd);
}

// A client that reads its play's end but not the recording: the next play starts at once and is
// not disturbed when the daemon later gives up on the first client.
TEST(DaemonConnections, AClientThatDoesNotReadItsRecordingDoesNotDisturbTheNextPlay) {
  daemon::Daemon d(fast_rig("result"));
  d.start();
  const std::vector<std::uint8_t> bytes = drive_at_2048(6.0);
  const int fd = connect_to(d.socket_path());
  ASSERT_GE(fd, 0);
  link::LineChannel first(fd);
  first.send_line("play " + std::to_string(bytes.size()));
  first.send_blob(bytes);
  std::string line;
  while (line.rfind("done ", 0) != 0) {
    const auto l = first.read_line();
    ASSERT_TRUE(l) << "the daemon hung up before the end of the play";
    line = *l;
  }
  EXPECT_EQ(line.rfind("done ok", 0), 0U) << line;
  // The recording (295 kB) does not fit the socket: the daemon's send stalls and gives up after
  // 500 ms, in the middle of this second play (4100 samples, 2 s), which must go on as if nothing happened.
  const auto second = link::ControlClient(d.socket_path()).play(drive_at_2048(2.0));
  EXPECT_EQ(second.reply.rfind("done ok lost=0 samples=4100 missing=0", 0), 0U) << second.reply;
  EXPECT_EQ(link::ControlClient(d.socket_path()).request("status").rfind("status state=IDLE", 0), 0U);
}

TEST(DaemonConnections, ASecondDaemonDoesNotTakeALiveSocketOver) {
  daemon::Daemon first(test::daemon_options("live"));
  first.start();
  {
    daemon::Daemon second(test::daemon_options("live"));
    try {
      second.start();
      ADD_FAILURE() << "the second daemon started on a live socket";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("another rigdrived answers on " + first.socket_path()), std::string::npos)
          << e.what();
    }
  }
  // The first still answers, at the same path, after the second has gone.
  EXPECT_EQ(link::ControlClient(first.socket_path()).request("estop"), "ok estop state=FAULT");
}

TEST(DaemonConnections, APathThatIsNotASocketIsNeitherUsedNorDeleted) {
  daemon::DaemonOptions o = test::daemon_options("file");
  { std::ofstream(o.rig.socket_path) << "precious\n"; }
  {
    daemon::Daemon d(o);
    try {
      d.start();
      ADD_FAILURE() << "started on a regular file";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("exists and is not a socket"), std::string::npos) << e.what();
    }
  }
  std::ifstream in(o.rig.socket_path);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "precious");
  std::filesystem::remove(o.rig.socket_path);
}

TEST(DaemonConnections, AStaleSocketIsReplacedAndOursIsRemovedOnExit) {
  daemon::DaemonOptions o = test::daemon_options("stale");
  // What a killed daemon leaves: a socket file nobody listens on.
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, o.rig.socket_path.c_str(), sizeof addr.sun_path - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ::close(fd);
  {
    daemon::Daemon d(o);
    d.start();
    EXPECT_EQ(link::ControlClient(d.socket_path()).request("status").rfind("status", 0), 0U);
  }
  EXPECT_FALSE(std::filesystem::exists(o.rig.socket_path));
  // A socket put in our place while we ran (by hand, by another daemon) is not ours to delete.
  {
    daemon::Daemon d(o);
    d.start();
    ASSERT_EQ(::unlink(o.rig.socket_path.c_str()), 0);
    const int other = ::socket(AF_UNIX, SOCK_STREAM, 0);
    ASSERT_EQ(::bind(other, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::close(other);
  }
  EXPECT_TRUE(std::filesystem::exists(o.rig.socket_path));
  std::filesystem::remove(o.rig.socket_path);
}

// The daemon object destroyed while a drive plays (without run()'s ramp-out: an error path of
// the program around it) ends every thread and leaves the client with a closed connection.
TEST(DaemonConnections, DestroyedMidPlayEndsCleanly) {
  std::future<std::string> playing;
  {
    daemon::Daemon d(test::daemon_options("destroy"));
    d.start();
    playing = std::async(std::launch::async, [path = d.socket_path()] {
      try {
        return link::ControlClient(path).play(test::drive_bytes(test::smooth_drive(4.0))).reply;
      } catch (const std::exception& e) {
        return std::string("error ") + e.what();
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
  }
  EXPECT_EQ(playing.get().rfind("error the daemon closed the connection", 0), 0U);
}
