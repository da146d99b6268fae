// rigdrived in-process with the embedded simulated trailer, driven through its control socket as
// the CLI drives it: status, a drive played and its recording returned, a drive over a limit
// refused before arming, stop mid-play, a peer outside the group refused (SO_PEERCRED), telemetry
// carrying every tick in order, and shutdown mid-play ramping out and finishing the recording.

#include "daemon_fixture.hpp"

#include "rigdrive/daemon/daemon.hpp"
#include "rigdrive/daemon/telemetry_messages.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/io/rpc3_stream.hpp"
#include "rigdrive/link/control_client.hpp"
#include "rigdrive/telemetry/publisher.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <future>

using namespace rigdrive;

namespace {

// The recording directories of this process's daemons go when the test program ends.
class RemoveRecordingDirs : public ::testing::Environment {
 public:
  void TearDown() override {
    const std::string suffix = "-" + std::to_string(::getpid());
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path(), ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("rigdrive-test-rec-", 0) == 0 && name.size() > suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        std::filesystem::remove_all(e.path(), ec);
      }
    }
  }
};
[[maybe_unused]] auto* const remove_recording_dirs = ::testing::AddGlobalTestEnvironment(new RemoveRecordingDirs);

using test::drive_bytes;
using test::recording_dir;
daemon::DaemonOptions options(const std::string& tag) { return test::daemon_options(tag); }

}  // namespace

TEST(DaemonSocket, PlaysADriveAndReturnsTheRecording) {
  daemon::Daemon d(options("play"));
  d.start();
  const auto drive = test::smooth_drive(1.5);
  link::ControlClient client(d.socket_path());
  const std::string status = client.request("status");
  EXPECT_EQ(status.rfind("status state=IDLE", 0), 0U) << status;
  // What a campaign's DaemonRig needs to know before it sends a drive.
  EXPECT_NE(status.find(" rate_hz=204.8 actuators=2 responses=2"), std::string::npos) << status;
  int progress_lines = 0;
  const auto r = client.play(drive_bytes(drive), [&](long long, long long n, const std::string&) {
    ++progress_lines;
    EXPECT_EQ(n, drive.samples());
  });
  ASSERT_FALSE(r.refused) << r.reply;
  EXPECT_EQ(r.reply.rfind("done ok lost=0 samples=" + std::to_string(drive.samples()), 0), 0U) << r.reply;
  EXPECT_GT(progress_lines, 5);
  const io::Rpc3File rsp = io::read_rpc3_from_memory(r.file);
  EXPECT_EQ(rsp.history.samples(), drive.samples());
  EXPECT_GE(rsp.history.find_channel("CMD_LEFT_Z"), 0);
  EXPECT_EQ(rsp.header.get("RIGDRIVE_LOST_TICKS"), "0");
  // The full record went to the recording directory as it played; the play window the client got
  // is the segment of it that starts at RIGDRIVE_FIRST_PLAY_SAMPLE.
  const auto at = r.reply.find(" recording=");
  ASSERT_NE(at, std::string::npos) << r.reply;
  const std::string path = r.reply.substr(at + 11, r.reply.find(' ', at + 11) - at - 11);
  EXPECT_EQ(std::filesystem::path(path).parent_path(), std::filesystem::path(recording_dir("play")));
  EXPECT_FALSE(std::filesystem::exists(path + io::partial_suffix));
  const io::Rpc3File full = io::read_rpc3(path);
  EXPECT_EQ(full.header.get(io::partial_key), "NO");
  const auto first = std::stoll(full.header.get("RIGDRIVE_FIRST_PLAY_SAMPLE").value_or("-1"));
  ASSERT_GT(first, 0) << "the ramp in comes first";
  ASSERT_GE(full.history.samples(), first + drive.samples());
  EXPECT_TRUE(full.history.data().middleRows(first, drive.samples()) == rsp.history.data())
      << "the window sent is the file's play segment";
  std::filesystem::remove_all(recording_dir("play"));
  // Telemetry: every tick, in order, and every drive sample once.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto samples = d.memory_telemetry()->messages_on(telemetry::sample_channel);
  ASSERT_GT(samples.size(), static_cast<std::size_t>(drive.samples()));
  long long played = 0;
  std::int64_t last_index = -1;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    rigdrive_lcm::sample_t m;
    ASSERT_GE(m.decode(samples[i].bytes.data(), 0, static_cast<int>(samples[i].bytes.size())), 0);
    if (m.drive_index >= 0) {
      EXPECT_EQ(m.drive_index, last_index + 1) << "sample " << i;
      last_index = m.drive_index;
      ++played;
    }
  }
  EXPECT_EQ(played, drive.samples());
  EXPECT_FALSE(d.memory_telemetry()->messages_on(telemetry::status_channel).empty());
}

TEST(DaemonSocket, DriveOverALimitIsRefusedBeforeArming) {
  daemon::Daemon d(options("refuse"));
  d.start();
  auto drive = test::smooth_drive(1.0);
  drive(100, 1) = 0.2;  // beyond the 0.08 m stroke
  link::ControlClient client(d.socket_path());
  const auto r = client.play(drive_bytes(drive));
  ASSERT_TRUE(r.refused);
  EXPECT_NE(r.reply.find("RIGHT_Z"), std::string::npos) << r.reply;
  EXPECT_NE(r.reply.find("sample 100"), std::string::npos) << r.reply;
  EXPECT_NE(r.reply.find("stroke_max_m"), std::string::npos) << r.reply;
  EXPECT_NE(client.request("status").find("state=IDLE"), std::string::npos);
}

TEST(DaemonSocket, StopFromAnotherClientRampsOut) {
  daemon::Daemon d(options("stop"));
  d.start();
  const auto drive = test::smooth_drive(4.0);
  auto playing = std::async(std::launch::async, [&] {
    link::ControlClient c(d.socket_path());
    return c.play(drive_bytes(drive));
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  link::ControlClient other(d.socket_path());
  EXPECT_EQ(other.request("stop").rfind("ok stop", 0), 0U);
  const auto r = playing.get();
  EXPECT_EQ(r.reply.rfind("done stopped", 0), 0U) << r.reply;
  const io::Rpc3File rsp = io::read_rpc3_from_memory(r.file);
  EXPECT_LT(rsp.history.samples(), drive.samples());
  EXPECT_EQ(other.request("reset").rfind("refused", 0), 0U) << "reset is for FAULT only";
}

TEST(DaemonSocket, EstopLatchesAndResetClears) {
  daemon::Daemon d(options("estop"));
  d.start();
  link::ControlClient c(d.socket_path());
  EXPECT_EQ(c.request("estop").rfind("ok estop state=FAULT", 0), 0U);
  const auto r = link::ControlClient(d.socket_path()).play(drive_bytes(test::smooth_drive(0.5)));
  EXPECT_TRUE(r.refused);
  EXPECT_NE(r.reply.find("reset"), std::string::npos) << r.reply;
  const std::string reset = c.request("reset");
  EXPECT_EQ(reset.rfind("ok reset state=IDLE", 0), 0U) << reset;
}

TEST(DaemonSocket, PeerOutsideTheGroupIsRefused) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to connect as another user (uid 65534)";
  daemon::DaemonOptions o = options("peer");
  o.socket_group_check = true;
  o.rig.socket_group = "root";
  daemon::Daemon d(o);
  d.start();
  // Open the file mode so the connection reaches the credential check (defence in depth: the
  // daemon refuses even when the file permissions would let a stranger in).
  ASSERT_EQ(::chmod(d.socket_path().c_str(), 0666), 0);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    std::string reply;
    if (::setgid(65534) == 0 && ::setuid(65534) == 0) {
      try {
        link::ControlClient c(o.rig.socket_path);
        reply = c.request("status");
      } catch (const std::exception& e) {
        reply = std::string("error ") + e.what();
      }
    } else {
      reply = "setuid failed";
    }
    (void)!::write(fds[1], reply.data(), reply.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string reply;
  char buf[512];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) reply.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  ::waitpid(pid, nullptr, 0);
  EXPECT_EQ(reply.rfind("refused uid 65534", 0), 0U) << reply;
  // Root (this process) is allowed.
  EXPECT_EQ(link::ControlClient(o.rig.socket_path).request("status").rfind("status", 0), 0U);
}

TEST(DaemonSocket, ShutdownWhilePlayingRampsOutAndFinishesTheRecording) {
  daemon::Daemon d(options("term"));
  d.start();
  const auto drive = test::smooth_drive(4.0);
  auto playing = std::async(std::launch::async, [&] {
    link::ControlClient c(d.socket_path());
    return c.play(drive_bytes(drive));
  });
  auto running = std::async(std::launch::async, [&] { return d.run(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  d.request_shutdown();  // what SIGTERM does
  EXPECT_EQ(running.get(), 0);
  const auto r = playing.get();
  EXPECT_EQ(r.reply.rfind("done stopped", 0), 0U) << r.reply;
  const io::Rpc3File rsp = io::read_rpc3_from_memory(r.file);
  EXPECT_GT(rsp.history.samples(), 0);
  EXPECT_NE(d.status_line().find("state=IDLE"), std::string::npos) << d.status_line();
}

// Nothing lost: rigdrived killed with SIGKILL mid-play leaves its recording as a partial file that
// reads as the playback up to the last flush: the ramp in from hold, then the drive as commanded.
TEST(DaemonSocket, KilledMidPlayLeavesAReadablePartialRecording) {
  daemon::DaemonOptions o = options("kill");
  o.rig.recording_flush_s = 0.1;
  std::filesystem::remove_all(o.rig.recording_dir);
  const auto drive = test::smooth_drive(8.0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      daemon::Daemon d(o);
      d.start();
      d.run();
    } catch (...) {
    }
    ::_exit(2);
  }
  // Wait for the control socket, then play; kill the daemon while the drive plays.
  std::unique_ptr<link::ControlClient> client = test::client_when_up(o.rig.socket_path);
  ASSERT_TRUE(client) << "rigdrived did not come up";
  long long progress_seen = 0;
  bool killed = false;
  try {
    client->play(drive_bytes(drive), [&](long long i, long long, const std::string&) {
      progress_seen = i;
      if (!killed && i > 400) {
        killed = true;
        ::kill(child, SIGKILL);
      }
    });
  } catch (const std::exception&) {
    // The connection dies with the daemon.
  }
  if (!killed) ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(killed) << "the drive ended before the kill";
  ASSERT_TRUE(WIFSIGNALED(status)) << "rigdrived ended on its own, status " << status;
  ::unlink(o.rig.socket_path.c_str());

  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(o.rig.recording_dir)) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1U);
  EXPECT_EQ(files[0].extension(), io::partial_suffix) << files[0];
  const io::Rpc3File f = io::read_rpc3(files[0].string());
  EXPECT_EQ(f.header.get(io::partial_key), "YES");
  EXPECT_EQ(f.header.get("RIGDRIVE_DRIVE_COMPLETED"), "NO");
  const auto first = std::stoll(f.header.get("RIGDRIVE_FIRST_PLAY_SAMPLE").value_or("-1"));
  ASSERT_GT(first, 0);
  // At most one flush interval (0.1 s, 21 ticks) and the kill's latency behind the progress seen.
  EXPECT_GE(f.history.samples(), first + 300) << "progress was at drive sample " << progress_seen;
  const Eigen::Index cmd = f.history.find_channel("CMD_LEFT_Z");
  ASSERT_GE(cmd, 0);
  EXPECT_EQ(f.history(0, cmd), 0.0) << "the recording starts at the hold position";
  for (Eigen::Index k = 0; first + k < f.history.samples(); ++k) {
    ASSERT_EQ(f.history(first + k, cmd), static_cast<double>(static_cast<float>(drive(k, 0)))) << "drive sample " << k;
  }
  std::filesystem::remove_all(o.rig.recording_dir);
}
