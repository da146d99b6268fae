// rigdrived as the operator runs it (the binary, --sim): every signal that would end it mid-play
// (SIGTERM, SIGINT, SIGHUP, SIGQUIT) ramps out, finishes the recording, sends it, removes its
// socket and exits 0. And --sim plays every sample on a machine kept busy by other work.

#include "daemon_fixture.hpp"

#include "rigdrive/daemon/daemon.hpp"
#include "rigdrive/link/control_client.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

using namespace rigdrive;

namespace {

const std::string rig_toml = test::trailer_rig_toml("realtime");

struct Played {
  link::ControlClient::PlayResult result;
  int exit_status = -1;
  bool socket_left = true;
  std::vector<std::filesystem::path> recordings;
};

Played play_and_signal(int sig) {
  const std::string tag = std::string("sig") + std::to_string(sig);
  const daemon::DaemonOptions o = test::daemon_options(tag);
  const std::string config = o.rig.recording_dir + ".toml";
  std::ofstream(config) << rig_toml;
  const std::string bin = std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrived";
  const pid_t child = ::fork();
  if (child == 0) {
    const std::string log = o.rig.recording_dir + ".log";
    if (std::freopen(log.c_str(), "w", stderr) == nullptr) ::_exit(126);
    ::execl(bin.c_str(), bin.c_str(), "--sim", "--no-lcm", "--no-mlock", "--any-user", "-c", config.c_str(), "--socket",
            o.rig.socket_path.c_str(), "--recording-dir", o.rig.recording_dir.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  Played p;
  std::unique_ptr<link::ControlClient> client = test::client_when_up(o.rig.socket_path);
  if (client) {
    bool sent = false;
    p.result = client->play(test::drive_bytes(test::smooth_drive(4.0)), [&](long long i, long long, const std::string&) {
      if (!sent && i > 200) {
        sent = true;
        ::kill(child, sig);
      }
    });
  } else {
    ::kill(child, SIGKILL);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  p.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  p.socket_left = std::filesystem::exists(o.rig.socket_path);
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(o.rig.recording_dir, ec)) p.recordings.push_back(e.path());
  std::filesystem::remove_all(o.rig.recording_dir, ec);
  std::filesystem::remove(config, ec);
  std::filesystem::remove(o.rig.recording_dir + ".log", ec);
  return p;
}

}  // namespace

class DaemonSignals : public ::testing::TestWithParam<int> {};

TEST_P(DaemonSignals, MidPlayRampsOutFinishesTheRecordingAndExitsZero) {
  const Played p = play_and_signal(GetParam());
  EXPECT_EQ(p.result.reply.rfind("done stopped", 0), 0U) << p.result.reply;
  EXPECT_FALSE(p.result.file.empty());
  EXPECT_EQ(p.exit_status, 0) << strsignal(GetParam());
  EXPECT_FALSE(p.socket_left);
  ASSERT_EQ(p.recordings.size(), 1U);
  EXPECT_EQ(p.recordings[0].extension(), ".rsp") << "finished, not .partial: " << p.recordings[0];
}

INSTANTIATE_TEST_SUITE_P(EverySignal, DaemonSignals, ::testing::Values(SIGTERM, SIGINT, SIGHUP, SIGQUIT),
                         [](const ::testing::TestParamInfo<int>& i) {
                           switch (i.param) {
                             case SIGTERM: return std::string("SIGTERM");
                             case SIGINT: return std::string("SIGINT");
                             case SIGHUP: return std::string("SIGHUP");
                             default: return std::string("SIGQUIT");
                           }
                         });

// Realtime pacing as the rig has it, and every core kept busy by other threads while it plays:
// the simulator (a normal thread of this process) answers late, and --sim must wait for it.
TEST(DaemonSim, PlaysEverySampleOnABusyMachine) {
  daemon::DaemonOptions o = test::daemon_options("busy");
  o.rig.pacing = rig::Pacing::realtime;
  daemon::Daemon d(o);
  d.start();
  std::atomic<bool> stop{false};
  std::vector<std::thread> burners;
  for (unsigned i = 0; i < 2 * std::max(1U, std::thread::hardware_concurrency()); ++i) {
    burners.emplace_back([&] {
      volatile double x = 1;
      while (!stop.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
    });
  }
  const auto drive = test::smooth_drive(3.0);
  const auto r = link::ControlClient(d.socket_path()).play(test::drive_bytes(drive));
  stop = true;
  for (auto& t : burners) t.join();
  EXPECT_EQ(r.reply.rfind("done ok lost=0 samples=" + std::to_string(drive.samples()) + " missing=0 last_fault=none", 0), 0U)
      << r.reply;
}
