// The vcan-labelled tests: SocketCanBus and the host's playback session against rigdrive-sim on
// a real kernel's vcan0. They need a kernel with CAN; tests/vm/run-vcan-tests provides one (QEMU)
// when the machine has none, and runs them directly where vcan0 exists.
//
// Exact assertions use lockstep pacing: the emulated VM stalls for milliseconds now and then, so
// realtime losses there are measured and reported, not held to zero (that is asserted natively on
// the in-process bus, tests/sim/test_playback.cpp).

#include "rigdrive/can/playback_session.hpp"
#include "rigdrive/can/protocol.hpp"
#include "rigdrive/can/socketcan_bus.hpp"
#include "rigdrive/daemon/daemon.hpp"
#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/daemon/recorder.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/link/control_client.hpp"
#include "rigdrive/link/control_protocol.hpp"
#include "rigdrive/schedule/play_summary.hpp"
#include "rigdrive/schedule/progress_file.hpp"
#include "rigdrive/sim/plant.hpp"
#include "rigdrive/sim/rig_nodes.hpp"
#include "rigdrive/sim/trailer.hpp"

#include "play_record.hpp"

#include <gtest/gtest.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <signal.h>
#include <sys/socket.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

using namespace rigdrive;
using namespace rigdrive::can;
using rigdrive::test::play_record;
using rigdrive::test::PlaybackResult;
using namespace std::chrono_literals;

namespace {

constexpr double rate = 204.8;
const std::string interface = "vcan0";

// A child process, ended with SIGTERM when the test is done.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool started() const { return pid_ > 0; }
  int stop() {
    if (pid_ <= 0) return status_;
    kill(pid_, SIGTERM);
    int st = 0;
    waitpid(pid_, &st, 0);
    pid_ = -1;
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    return status_;
  }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

std::string sim_binary() { return std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive-sim"; }
std::string trailer_config() { return std::string(RIGDRIVE_SOURCE_DIR) + "/config/sim-trailer.toml"; }

SocketCanBus open_host() {
  return SocketCanBus(SocketCanOptions{interface, host_filters(), false, true, 1 << 20});
}

// Starts rigdrive-sim and waits for its first heartbeat, so the playback does not race its start.
std::unique_ptr<Child> start_sim(std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {sim_binary(), "--interface", interface, "--config", trailer_config()};
  args.insert(args.end(), extra.begin(), extra.end());
  auto child = std::make_unique<Child>(args);
  EXPECT_TRUE(child->started()) << sim_binary();
  SocketCanBus watch(SocketCanOptions{interface, {{ids::heartbeat_base + 1, 0x7FF}}, false, true, 0});
  Frame f;
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < give_up) {
    if (watch.receive(f, 100ms) == IoResult::ok) return child;
  }
  ADD_FAILURE() << "rigdrive-sim sent no heartbeat within 20 s";
  return child;
}

SessionConfig trailer_session(Pacing pacing) {
  SessionConfig c;
  c.actuators = 2;
  c.response_channels = 2;
  c.sample_rate_hz = rate;
  c.pacing = pacing;
  c.lockstep_timeout = 500ms;  // generous: QEMU stalls are milliseconds, not seconds
  return c;
}

signal::TimeHistory noise(Eigen::Index samples, double rms_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  signal::TimeHistory d(signal::numbered_channels(2, "m"), rate, samples);
  for (int c = 0; c < 2; ++c) {
    double y = 0;
    for (Eigen::Index t = 0; t < samples; ++t) d(t, c) = y = 0.6 * y + 0.4 * normal(rng);
    const double taper = std::min<double>(51, static_cast<double>(samples) / 4);
    for (Eigen::Index t = 0; t < samples; ++t) {
      const double w = std::min({1.0, static_cast<double>(t) / taper, static_cast<double>(samples - 1 - t) / taper});
      d(t, c) *= w * rms_m;
    }
  }
  return d;
}

// The samples of a recorded response that differ from the offline trailer's answer to the drive
// as it went on the wire (quantized to 1 um), compared in float32 as the frames carry them.
int ticks_unlike_the_offline_trailer(const signal::TimeHistory& drive, const PlaybackResult& r) {
  signal::TimeHistory q = drive;
  q.data() = (drive.data().array() / 1e-6).round() * 1e-6;
  sim::TrailerAxle offline{sim::TrailerParams{}};
  const auto expected = sim::simulate(offline, q);
  int mismatches = 0;
  for (Eigen::Index t = 0; t < drive.samples(); ++t) {
    for (int j = 0; j < 2; ++j) mismatches += r.response(t, j) != static_cast<float>(expected(t, j)) ? 1 : 0;
  }
  return mismatches;
}

// What a CAN controller's driver delivers when it goes bus-off (or restarts): an error frame.
// vcan has no controller, so the test sends the frame itself through a raw socket; the kernel
// hands it to every socket whose CAN_RAW_ERR_FILTER asks for that error class, as it would the
// driver's.
void inject_error_frame(std::uint32_t error_class) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(fd, 0) << std::strerror(errno);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(interface.c_str()));
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << std::strerror(errno);
  can_frame cf{};
  cf.can_id = CAN_ERR_FLAG | error_class;
  cf.len = CAN_ERR_DLC;
  ASSERT_EQ(::write(fd, &cf, sizeof cf), static_cast<ssize_t>(sizeof cf)) << std::strerror(errno);
  ::close(fd);
}

void ip(const std::string& args) {
  const std::string cmd = "ip link set " + interface + " " + args;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

}  // namespace

TEST(VcanSocket, RoundTripWithKernelTimestampsAndFilters) {
  SocketCanBus tx(SocketCanOptions{interface, {}, false, true, 0});
  SocketCanBus sync_only(SocketCanOptions{interface, {{ids::sync, 0x7FF}}, false, true, 0});
  ASSERT_EQ(tx.send(encode(Command{1, 5, 5, 0}), 10ms), IoResult::ok);
  ASSERT_EQ(tx.send(encode(Sync{77}), 10ms), IoResult::ok);
  Frame f;
  ASSERT_EQ(sync_only.receive(f, 1s), IoResult::ok);
  EXPECT_TRUE(same_on_wire(f, encode(Sync{77})));
  const auto wall = std::chrono::system_clock::now().time_since_epoch();
  EXPECT_NEAR(static_cast<double>(f.timestamp_ns), static_cast<double>(std::chrono::nanoseconds(wall).count()), 5e9)
      << "SO_TIMESTAMPNS gives the kernel's receive time";
  EXPECT_EQ(sync_only.receive(f, 50ms), IoResult::timeout);  // the COMMAND was filtered out
  EXPECT_EQ(tx.receive(f, 50ms), IoResult::timeout);         // own frames are not received
  EXPECT_EQ(tx.state(), BusState::active);
}

TEST(VcanSocket, ReceiveQueueOverflowIsCounted) {
  SocketCanBus rx(SocketCanOptions{interface, {}, false, true, 1});  // the kernel's minimum buffer
  SocketCanBus tx(SocketCanOptions{interface, {}, false, true, 0});
  for (std::uint32_t t = 0; t < 2000; ++t) ASSERT_EQ(tx.send(encode(Sync{t}), 100ms), IoResult::ok);
  // The kernel stamps each queued frame with the drop count at its enqueue: the frames queued
  // before the overflow carry 0, so drain them and look at one sent afterwards.
  Frame f;
  int queued = 0;
  while (rx.receive(f, 20ms) == IoResult::ok) ++queued;
  ASSERT_GT(queued, 0);
  ASSERT_LT(queued, 2000) << "the small receive buffer did not overflow";
  ASSERT_EQ(tx.send(encode(Sync{5000}), 100ms), IoResult::ok);
  ASSERT_EQ(rx.receive(f, 1s), IoResult::ok);
  EXPECT_EQ(rx.statistics().rx_dropped, 2000U - static_cast<unsigned>(queued)) << "SO_RXQ_OVFL reports the drops";
}

TEST(VcanSocket, InterfaceDownIsReportedNotSpunOn) {
  SocketCanBus bus(SocketCanOptions{interface, {}, false, true, 0});
  ip("down");
  const IoResult r = bus.send(encode(Sync{1}), 50ms);
  ip("up");
  EXPECT_EQ(r, IoResult::bus_down);
  EXPECT_EQ(bus.statistics().last_errno, ENETDOWN);
  ASSERT_EQ(bus.send(encode(Sync{2}), 50ms), IoResult::ok);
  EXPECT_EQ(bus.state(), BusState::active);
}

// Frames queued before the interface went down are still read after it; reading them must not
// take the bus for up again (the session would ramp out on a dead bus and call it active).
TEST(VcanSocket, FramesQueuedBeforeADownDoNotBringTheBusUp) {
  SocketCanBus rx(SocketCanOptions{interface, {}, false, true, 0});
  SocketCanBus tx(SocketCanOptions{interface, {}, false, true, 0});
  for (std::uint32_t t = 0; t < 3; ++t) ASSERT_EQ(tx.send(encode(Sync{t}), 100ms), IoResult::ok);
  ip("down");
  Frame f;
  int results[2] = {0, 0};  // bus_down, ok
  for (int i = 0; i < 8; ++i) {
    const IoResult r = rx.receive(f, 20ms);
    if (r == IoResult::bus_down) ++results[0];
    if (r == IoResult::ok) ++results[1];
  }
  const BusState while_down = rx.state();
  EXPECT_EQ(tx.send(encode(Sync{8}), 10ms), IoResult::bus_down);  // and takes the sender's pending error
  ip("up");
  EXPECT_GE(results[0], 1) << "the down is reported to the reader";
  EXPECT_EQ(while_down, BusState::down) << results[1] << " queued frames were read after the down";
  ASSERT_EQ(tx.send(encode(Sync{9}), 100ms), IoResult::ok);
  ASSERT_EQ(rx.receive(f, 1s), IoResult::ok);
  EXPECT_EQ(rx.state(), BusState::active) << "a frame read with the interface up clears the down";
}

TEST(VcanSocket, MissingInterfaceIsNamed) {
  try {
    SocketCanBus bus(SocketCanOptions{"vcan9", {}, false, true, 0});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CAN interface 'vcan9' does not exist"), std::string::npos) << e.what();
  }
}

TEST(VcanSim, LockstepTwentySecondsZeroLossesEveryTickMatched) {
  auto sim = start_sim();
  SocketCanBus host = open_host();
  PlaybackSession session(host, trailer_session(Pacing::lockstep));
  const auto drive = noise(4096, 0.005, 1);
  const auto t0 = std::chrono::steady_clock::now();
  const PlaybackResult r = play_record(session, drive, 1e-6);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("lockstep: 4096 ticks in %.1f s, %llu lost, %llu late\n", seconds,
              static_cast<unsigned long long>(r.counters.lost_samples()),
              static_cast<unsigned long long>(r.counters.late_frames));
  EXPECT_EQ(r.counters.complete_ticks, 4096U);
  EXPECT_EQ(r.counters.lost_samples(), 0U);
  EXPECT_EQ(r.counters.bad_crc, 0U);
  EXPECT_EQ(r.fault.kind, SessionFault::none) << to_string(r.fault.kind) << " node " << int(r.fault.node);
  // Every tick matched: the same plant offline gives each tick's response, bit for bit in f32.
  EXPECT_EQ(ticks_unlike_the_offline_trailer(drive, r), 0);
  EXPECT_EQ(sim->stop(), 0);
}

// rigdrive-sim --fmu: the trailer plant packaged as an FMI 2.0 co-simulation FMU (tests/fmu)
// served on vcan0 answers every tick as the offline trailer does.
TEST(VcanSim, FmuServedInLockstepAnswersAsTheOfflineTrailer) {
  auto sim = start_sim({"--fmu", std::string(RIGDRIVE_TEST_FMU_DIR) + "/trailer.fmu"});
  SocketCanBus host = open_host();
  PlaybackSession session(host, trailer_session(Pacing::lockstep));
  const auto drive = noise(2048, 0.005, 3);
  const PlaybackResult r = play_record(session, drive, 1e-6);
  EXPECT_EQ(r.counters.complete_ticks, 2048U);
  EXPECT_EQ(r.counters.lost_samples(), 0U);
  EXPECT_EQ(r.fault.kind, SessionFault::none) << to_string(r.fault.kind) << " node " << int(r.fault.node);
  EXPECT_EQ(ticks_unlike_the_offline_trailer(drive, r), 0);
  EXPECT_EQ(sim->stop(), 0);
}

TEST(VcanSim, RealtimeRunsAndReportsItsLosses) {
  auto sim = start_sim();
  SocketCanBus host = open_host();
  SessionConfig c = trailer_session(Pacing::realtime);
  c.max_consecutive_losses = 1 << 30;  // measure, do not stop
  c.watch_node_heartbeats = false;
  PlaybackSession session(host, c);
  const PlaybackResult r = play_record(session, noise(2048, 0.005, 2), 1e-6);  // 10 s
  const double lost_pct = 100.0 * static_cast<double>(2048 - r.counters.complete_ticks) / 2048;
  std::printf("realtime: 2048 ticks, %llu complete (%.2f %% incomplete), %llu frames lost, %llu late, %llu overruns\n",
              static_cast<unsigned long long>(r.counters.complete_ticks), lost_pct,
              static_cast<unsigned long long>(r.counters.lost_samples()),
              static_cast<unsigned long long>(r.counters.late_frames),
              static_cast<unsigned long long>(r.counters.overruns));
  ::testing::Test::RecordProperty("realtime_lost_frames", std::to_string(r.counters.lost_samples()));
  EXPECT_EQ(r.counters.ticks, 2048U);
  EXPECT_EQ(r.counters.bad_crc, 0U);
  // The loss count depends on the machine (QEMU's emulation stalls, and other load on the
  // host): it is reported above, not asserted. The record must run to its end and the path work.
  EXPECT_GT(r.counters.complete_ticks, 0U);
}

TEST(VcanSim, CandumpSeesExactlyTheProtocolFrames) {
  auto sim = start_sim();
  const char* tmp = std::getenv("TMPDIR");
  const std::string log = std::string(tmp != nullptr ? tmp : "/tmp") + "/rigdrive-candump.log";
  std::remove(log.c_str());
  // Line-buffered, so what candump has seen is in the file at once.
  auto dump = std::make_unique<Child>(
      std::vector<std::string>{"/bin/sh", "-c", "exec stdbuf -oL candump -L " + interface + " > " + log});
  // candump takes a while to start in an emulated VM: probe with a frame outside the protocol
  // (0x7E0, left out of the analysis below) until it shows up in the log.
  {
    SocketCanBus probe(SocketCanOptions{interface, {}, false, true, 0});
    Frame marker;
    marker.id = 0x7E0;
    marker.dlc = 1;
    bool capturing = false;
    const auto give_up = std::chrono::steady_clock::now() + 30s;
    while (!capturing && std::chrono::steady_clock::now() < give_up) {
      probe.send(marker, 10ms);
      std::this_thread::sleep_for(100ms);
      std::ifstream peek(log);
      std::stringstream text;
      text << peek.rdbuf();
      capturing = text.str().find("7E0#") != std::string::npos;
    }
    ASSERT_TRUE(capturing) << "candump did not start capturing within 30 s";
  }
  {
    SocketCanBus host = open_host();
    PlaybackSession session(host, trailer_session(Pacing::lockstep));
    const PlaybackResult r = play_record(session, noise(100, 0.005, 3), 1e-6);
    EXPECT_EQ(r.counters.lost_samples(), 0U);
    // Long enough for candump to write the last frames, well short of the nodes' 300 ms host
    // heartbeat watch (which would add their EMCY frames).
    std::this_thread::sleep_for(100ms);
  }
  dump->stop();
  std::ifstream in(log);
  ASSERT_TRUE(in) << log;
  std::string line;
  std::map<std::uint32_t, int> per_id;
  std::vector<std::pair<std::uint32_t, std::string>> frames;
  int bad_crc = 0, bad_dlc = 0, unknown = 0;
  while (std::getline(in, line)) {
    // "(1700000000.123456) vcan0 181#C01DFEFF45230500"
    std::istringstream ls(line);
    std::string stamp, ifname, frame_text;
    ls >> stamp >> ifname >> frame_text;
    const auto hash = frame_text.find('#');
    ASSERT_NE(hash, std::string::npos) << line;
    Frame f;
    f.id = static_cast<std::uint32_t>(std::stoul(frame_text.substr(0, hash), nullptr, 16));
    if (f.id == 0x7E0) continue;  // the start probe
    const std::string hex = frame_text.substr(hash + 1);
    f.dlc = static_cast<std::uint8_t>(hex.size() / 2);
    for (int i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
    const FrameClass c = classify(f.id);
    ++per_id[f.id];
    frames.emplace_back(f.id, hex);
    Feedback fb;
    Command cmd;
    Response rs;
    Sync s;
    Heartbeat hb;
    switch (c.kind) {
      case FrameKind::feedback: bad_crc += decode(f, fb) != DecodeError::none; break;
      case FrameKind::command: bad_crc += decode(f, cmd) != DecodeError::none; break;
      case FrameKind::response: bad_crc += decode(f, rs) != DecodeError::none; break;
      case FrameKind::sync: bad_dlc += decode(f, s) != DecodeError::none; break;
      case FrameKind::heartbeat: bad_dlc += decode(f, hb) != DecodeError::none; break;
      default: ++unknown; break;
    }
  }
  EXPECT_EQ(bad_crc, 0);
  EXPECT_EQ(bad_dlc, 0);
  EXPECT_EQ(unknown, 0);
  // Per tick: COMMAND(1), COMMAND(2), SYNC, then FEEDBACK(1,2) and RESPONSE(1,2): 100 of each.
  for (const std::uint32_t id : {0x201U, 0x202U, 0x080U, 0x181U, 0x182U, 0x281U, 0x282U}) {
    EXPECT_EQ(per_id[id], 100) << std::hex << "0x" << id;
  }
  // Heartbeats of both actuators, the DAQ and the host; nothing else on the bus.
  for (const std::uint32_t id : {0x701U, 0x702U, 0x740U, 0x77FU}) EXPECT_GT(per_id[id], 0) << std::hex << id;
  EXPECT_EQ(per_id.size(), 11U);
  // Order within a tick: both COMMANDs come before their SYNC.
  int commands_since_sync = 0, syncs_checked = 0;
  for (const auto& [id, hex] : frames) {
    if (id == 0x201 || id == 0x202) ++commands_since_sync;
    if (id == 0x080) {
      EXPECT_EQ(commands_since_sync, 2);
      commands_since_sync = 0;
      ++syncs_checked;
    }
  }
  EXPECT_EQ(syncs_checked, 100);
}

TEST(VcanSim, BadCrcIsCountedAndDropped) {
  auto sim = start_sim({"--fault", "corrupt=0.02", "--fault", "seed=3"});
  SocketCanBus host = open_host();
  SessionConfig c = trailer_session(Pacing::lockstep);
  c.lockstep_timeout = 200ms;
  c.max_consecutive_losses = 1000;
  PlaybackSession session(host, c);
  const PlaybackResult r = play_record(session, noise(200, 0.005, 4), 1e-6);
  EXPECT_GT(r.counters.bad_crc, 0U);
  EXPECT_EQ(r.counters.lost_samples(), r.counters.bad_crc);
}

TEST(VcanSim, SilentNodeIsDetectedWithinTheConfiguredTicks) {
  auto sim = start_sim({"--fault", "silent=100:2"});
  SocketCanBus host = open_host();
  SessionConfig c = trailer_session(Pacing::lockstep);
  c.lockstep_timeout = 50ms;
  c.max_consecutive_losses = 3;
  PlaybackSession session(host, c);
  const PlaybackResult r = play_record(session, noise(110, 0.005, 5), 1e-6);
  EXPECT_EQ(r.fault.kind, SessionFault::node_silent) << to_string(r.fault.kind);
  EXPECT_EQ(r.fault.node, 2);
  EXPECT_EQ(r.fault.tick, 102U);
}

TEST(VcanSim, SimRampsToHoldWhenTheHostHeartbeatStops) {
  auto sim = start_sim();
  SocketCanBus host = open_host();
  SessionConfig c = trailer_session(Pacing::realtime);
  c.max_consecutive_losses = 1 << 30;
  c.watch_node_heartbeats = false;
  PlaybackSession session(host, c);
  const std::int32_t offset[2] = {20000, 20000};
  session.arm();
  for (int t = 0; t < 205; ++t) session.run_tick(offset, command_flags::enable);
  ASSERT_EQ(session.fault().kind, SessionFault::none);
  session.set_host_heartbeat(false);
  for (int t = 0; t < 300; ++t) session.run_tick(offset, command_flags::enable);  // ~1.5 s
  EXPECT_EQ(session.fault().kind, SessionFault::emcy);
  EXPECT_EQ(session.last_emcy().error_code, sim::emcy_codes::host_heartbeat_lost);
  SessionConfig pc = trailer_session(Pacing::lockstep);
  pc.watch_node_heartbeats = false;
  PlaybackSession probe(host, pc);
  probe.arm();
  const TickSample& s = probe.run_tick(offset, command_flags::enable);
  ASSERT_TRUE(s.feedback_received[0]);
  EXPECT_NEAR(s.positions_counts[0], 0, 200);
  EXPECT_FALSE(s.feedback_status[0] & feedback_status::enabled);
  EXPECT_TRUE(s.feedback_status[0] & feedback_status::fault);
}

TEST(VcanSim, InterfaceGoingDownIsReportedNotSpunOn) {
  auto sim = start_sim();
  SocketCanBus host = open_host();
  PlaybackSession session(host, trailer_session(Pacing::lockstep));
  std::thread killer([] {
    std::this_thread::sleep_for(500ms);
    std::system(("ip link set " + interface + " down").c_str());
  });
  const auto t0 = std::chrono::steady_clock::now();
  const PlaybackResult r = play_record(session, noise(100000, 0.002, 6), 1e-6);
  killer.join();
  ip("up");
  EXPECT_EQ(r.fault.kind, SessionFault::bus_down) << to_string(r.fault.kind);
  EXPECT_EQ(host.state(), BusState::down);
  EXPECT_LT(r.counters.ticks, 100000U);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 30s);
}

TEST(VcanSocket, BusOffErrorFrameSetsTheStateAndRestartClearsIt) {
  SocketCanBus bus(SocketCanOptions{interface, {}, false, true, 0});
  inject_error_frame(CAN_ERR_BUSOFF);
  Frame f;
  EXPECT_EQ(bus.receive(f, 200ms), IoResult::timeout) << "error frames are consumed, never returned";
  EXPECT_EQ(bus.state(), BusState::bus_off);
  EXPECT_EQ(bus.statistics().bus_off_events, 1U);
  EXPECT_EQ(bus.statistics().error_frames, 1U);
  inject_error_frame(CAN_ERR_RESTARTED);
  EXPECT_EQ(bus.receive(f, 200ms), IoResult::timeout);
  EXPECT_EQ(bus.state(), BusState::active);
}

// The daemon's engine playing to rigdrive-sim over vcan0: a bus-off error frame mid-play is a
// fault with cause bus_off, the command ramps out to hold (recorded: a ramp, not a step), FAULT
// latches.
namespace {

// The daemon's trailer rig on vcan0: lockstep, generous timeouts for QEMU's stalls.
rig::RigConfig vcan_trailer_rig() {
  rig::RigConfig rig;
  rig.sample_rate_hz = rate;
  rig.pacing = rig::Pacing::lockstep;
  rig.lockstep_timeout_s = 0.5;
  rig.ramp_in_s = 0.25;
  rig.ramp_out_s = 0.25;
  rig.max_consecutive_lost = 1 << 20;  // only the bus state may raise this fault
  rig.heartbeat_timeout_s = 5.0;       // QEMU stalls must not look like a lost node
  for (int i = 0; i < 2; ++i) {
    rig::ActuatorConfig a;
    a.name = "A" + std::to_string(i + 1);
    a.node = static_cast<std::uint8_t>(i + 1);
    rig.actuators.push_back(a);
  }
  rig.responses = {{"R1", "m/s^2", 1}, {"R2", "m/s^2", 2}};
  rig::validate(rig);
  return rig;
}

// A smooth sine of 1.5 Hz under a half-sine taper, opposite on the two sides.
signal::TimeHistory tapered_sine(Eigen::Index samples) {
  signal::TimeHistory drive({{"A1", "m"}, {"A2", "m"}}, rate, samples);
  for (Eigen::Index k = 0; k < drive.samples(); ++k) {
    const double x = 0.01 * std::sin(3.141592653589793 * static_cast<double>(k) / static_cast<double>(samples - 1)) *
                     std::sin(2 * 3.141592653589793 * 1.5 * static_cast<double>(k) / rate);
    drive(k, 0) = x;
    drive(k, 1) = -x;
  }
  return drive;
}

// The command of the ramp out in `rec` (the last ramp_out ticks) is a ramp to hold, not a step.
void expect_ramped_out(const daemon::Recording& rec, const rig::RigConfig& rig) {
  const Eigen::Index cmd = rec.full.find_channel("CMD_A1");
  const Eigen::Index last = rec.full.samples() - 1;
  const int ramp_out = rig.ramp_ticks(rig.ramp_out_s);
  EXPECT_EQ(rec.full(last, cmd), 0.0) << "ramped out to hold";
  const double from = std::fabs(rec.full(last - ramp_out, cmd));
  for (Eigen::Index t = last - ramp_out + 1; t <= last; ++t) {
    EXPECT_LE(std::fabs(rec.full(t, cmd) - rec.full(t - 1, cmd)), 3.141592653589793 * from / (2.0 * ramp_out) + 1e-12)
        << "tick " << t;
  }
}

// The engine playing `drive` to rigdrive-sim over vcan0 until the recording is complete.
struct VcanPlay {
  daemon::Recording rec;
  std::vector<daemon::FaultEvent> faults;
  daemon::PlaybackState state = daemon::PlaybackState::idle;
};
VcanPlay play_on_vcan(const rig::RigConfig& rig, const signal::TimeHistory& drive) {
  SocketCanBus host = open_host();
  can::PlaybackSession session(host, daemon::session_config(rig));
  rt::Handoff<daemon::TickRecord> records(8192);
  rt::Handoff<daemon::FaultEvent> faults(64);
  daemon::PlaybackEngine engine(rig, session, &records, nullptr, &faults);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig);
  daemon::Recorder recorder(rig, loaded.samples);
  EXPECT_TRUE(engine.request({daemon::RequestKind::arm, &loaded}));
  engine.tick();
  EXPECT_TRUE(engine.request({daemon::RequestKind::start, nullptr}));
  for (int t = 0; t < 5000 && !recorder.finished(); ++t) {
    engine.tick();
    daemon::TickRecord r;
    while (records.pop(r)) recorder.add(r);
  }
  EXPECT_TRUE(recorder.finished());
  VcanPlay p{recorder.result(), {}, engine.state()};
  daemon::FaultEvent e;
  while (faults.pop(e)) p.faults.push_back(e);
  return p;
}

// Half the peak of the left spindle's response to `drive`, from the trailer run offline.
double half_peak_left(const signal::TimeHistory& drive) {
  sim::TrailerAxle plant{sim::TrailerParams{}};
  return 0.5 * sim::simulate(plant, drive).channel(0).cwiseAbs().maxCoeff();
}

}  // namespace

// A response beyond its abort level over vcan0: a response_abort fault naming channel, drive
// sample and value (the recorded response holds it, and nothing before it was beyond), ramped out.
TEST(VcanDaemon, ResponseBeyondItsAbortLevelFaultsAndRampsOut) {
  auto sim = start_sim();
  rig::RigConfig rig = vcan_trailer_rig();
  const signal::TimeHistory drive = tapered_sine(1000);
  const double level = half_peak_left(drive);
  rig.responses[0].abort_level = level;
  rig.responses[0].abort_count = 2;
  const VcanPlay p = play_on_vcan(rig, drive);
  EXPECT_EQ(p.state, daemon::PlaybackState::fault);
  ASSERT_FALSE(p.faults.empty());
  const daemon::FaultEvent& e = p.faults[0];
  EXPECT_EQ(e.cause, daemon::FaultCause::response_abort) << daemon::describe(e);
  EXPECT_EQ(e.channel, 1) << daemon::describe(e);
  EXPECT_EQ(e.state, daemon::PlaybackState::playing) << daemon::describe(e);
  EXPECT_EQ(e.limit, level);
  EXPECT_GT(std::fabs(e.value), level) << daemon::describe(e);
  ASSERT_GE(e.drive_index, 1) << daemon::describe(e);
  const signal::TimeHistory& w = p.rec.window;
  ASSERT_EQ(w.samples(), e.drive_index + 1) << daemon::describe(e);
  EXPECT_EQ(w(e.drive_index, 0), e.value);
  EXPECT_GT(std::fabs(w(e.drive_index - 1, 0)), level) << "abort_count 2: the sample before was beyond too";
  for (Eigen::Index k = 0; k + 1 < e.drive_index; ++k) {
    ASSERT_FALSE(std::fabs(w(k, 0)) > level && std::fabs(w(k + 1, 0)) > level) << "two beyond in a row earlier, at " << k;
  }
  EXPECT_TRUE(p.rec.ended_in_fault);
  expect_ramped_out(p.rec, rig);
}

// A warning level over vcan0: the drive plays to its end, each excursion warned once.
TEST(VcanDaemon, ResponseBeyondItsWarningLevelWarnsAndPlaysOn) {
  auto sim = start_sim();
  rig::RigConfig rig = vcan_trailer_rig();
  const signal::TimeHistory drive = tapered_sine(1000);
  const double level = half_peak_left(drive);
  rig.responses[0].warning_level = level;
  const VcanPlay p = play_on_vcan(rig, drive);
  EXPECT_EQ(p.state, daemon::PlaybackState::idle);
  EXPECT_TRUE(p.faults.empty());
  EXPECT_TRUE(p.rec.drive_completed);
  ASSERT_FALSE(p.rec.warnings.empty());
  // Excursions of the recorded response beyond the level: one warning each, at its first sample.
  std::vector<std::uint32_t> starts;
  bool beyond = false;
  for (Eigen::Index t = 0; t < p.rec.full.samples(); ++t) {
    const bool now = std::fabs(p.rec.full(t, 0)) > level;
    if (now && !beyond) starts.push_back(p.rec.first_tick + static_cast<std::uint32_t>(t));
    beyond = now;
  }
  ASSERT_EQ(p.rec.warnings.size(), starts.size());
  for (std::size_t i = 0; i < starts.size(); ++i) {
    EXPECT_EQ(p.rec.warnings[i].tick, starts[i]) << i;
    EXPECT_EQ(p.rec.warnings[i].channel, 0);
  }
}

TEST(VcanDaemon, BusOffWhilePlayingFaultsAndRampsOut) {
  auto sim = start_sim();
  const rig::RigConfig rig = vcan_trailer_rig();
  SocketCanBus host = open_host();
  can::PlaybackSession session(host, daemon::session_config(rig));
  rt::Handoff<daemon::TickRecord> records(8192);
  rt::Handoff<daemon::FaultEvent> faults(64);
  daemon::PlaybackEngine engine(rig, session, &records, nullptr, &faults);
  const signal::TimeHistory drive = tapered_sine(1000);
  const daemon::LoadedDrive loaded = daemon::load_drive(drive, rig);
  daemon::Recorder recorder(rig, loaded.samples);
  ASSERT_TRUE(engine.request({daemon::RequestKind::arm, &loaded}));
  engine.tick();
  ASSERT_TRUE(engine.request({daemon::RequestKind::start, nullptr}));
  for (int t = 0; t < 3000 && !recorder.finished(); ++t) {
    if (t == 300) {
      ASSERT_EQ(engine.state(), daemon::PlaybackState::playing);
      inject_error_frame(CAN_ERR_BUSOFF);
    }
    engine.tick();
    daemon::TickRecord r;
    while (records.pop(r)) recorder.add(r);
  }
  ASSERT_TRUE(recorder.finished());
  EXPECT_EQ(engine.state(), daemon::PlaybackState::fault);
  daemon::FaultEvent e;
  ASSERT_TRUE(faults.pop(e));
  EXPECT_EQ(e.cause, daemon::FaultCause::bus_off) << daemon::describe(e);
  EXPECT_EQ(e.state, daemon::PlaybackState::playing);
  EXPECT_GE(e.tick, 300U) << daemon::describe(e);
  EXPECT_LE(e.tick, 303U) << "seen within a tick or two of the error frame: " << daemon::describe(e);
  expect_ramped_out(recorder.result(), rig);
  inject_error_frame(CAN_ERR_RESTARTED);  // leave vcan0's readers as they were
}

namespace {

std::map<std::string, std::string> daemon_status(const std::string& socket) {
  std::map<std::string, std::string> f;
  for (const auto& [k, v] : link::parse_fields(link::ControlClient(socket).request("status"))) f[k] = v;
  return f;
}

// Polls rigdrived's status until `done` holds or `seconds` pass; returns the last status.
template <typename Done>
std::map<std::string, std::string> wait_for_status(const std::string& socket, Done done, double seconds) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long long>(seconds * 1000));
  std::map<std::string, std::string> f;
  while (std::chrono::steady_clock::now() < give_up) {
    try {
      f = daemon_status(socket);
      if (done(f)) return f;
    } catch (const std::exception&) {
    }
    std::this_thread::sleep_for(50ms);
  }
  return f;
}

}  // namespace

// A durability schedule played by rigdrived over vcan0 to rigdrive-sim: two drives, one twice
// and one at level 0.5 joined by a taper, two cycles (6 plays). Stopped during the second play
// and resumed, every play of the plan is in the summary exactly once, in order, and the rig did
// not fault.
TEST(VcanDaemon, ScheduleStoppedAndResumedPlaysEveryRepeatExactlyOnce) {
  auto sim = start_sim();
  const std::string dir = ::testing::TempDir() + "vcan-schedule-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir + "/in");
  daemon::DaemonOptions o;
  o.rig = vcan_trailer_rig();
  o.rig.can_interface = interface;
  o.rig.socket_path = dir + "/control.sock";
  o.rig.recording_dir = dir + "/rec";
  o.use_lcm = false;
  o.lock_memory = false;
  o.socket_group_check = false;
  daemon::Daemon d(o);
  d.start();

  io::Rpc3WriteOptions w;
  w.floating_point = true;
  w.date = "";
  io::write_rpc3(dir + "/in/a.drv", tapered_sine(410), w);
  io::write_rpc3(dir + "/in/b.drv", tapered_sine(300), w);
  const std::string schedule = dir + "/in/SCHEDULE.toml";
  std::ofstream(schedule) << "[schedule]\nrepeats = 2\n[[entry]]\ndrive = \"a.drv\"\nrepeats = 2\n"
                             "[[entry]]\ndrive = \"b.drv\"\nlevel = 0.5\njoin_s = 0.2\n";
  const std::string socket = d.socket_path();
  const std::string reply = link::ControlClient(socket).request("schedule run " + schedule);
  ASSERT_EQ(reply.rfind("ok schedule started play=0 plays=6", 0), 0u) << reply;
  auto f = wait_for_status(socket, [](auto& s) { return s["schedule_play"] == "1"; }, 60.0);
  ASSERT_EQ(f["schedule_play"], "1") << d.status_line();
  const std::string stopped = link::ControlClient(socket).request("schedule stop");
  EXPECT_EQ(stopped.rfind("ok stop", 0), 0u) << stopped;
  f = wait_for_status(socket, [](auto& s) { return s["schedule"] != "playing" && s["state"] == "IDLE"; }, 60.0);
  ASSERT_EQ(f["schedule"], "interrupted") << d.status_line();
  const std::string next = std::to_string(schedule::read_progress(o.rig.recording_dir + "/schedule/progress").next_play);

  const std::string resumed = link::ControlClient(socket).request("schedule resume");
  ASSERT_EQ(resumed.rfind("ok schedule resumed play=" + next + " plays=6", 0), 0u) << resumed;
  f = wait_for_status(socket, [](auto& s) { return s["schedule"] != "playing"; }, 120.0);
  EXPECT_EQ(f["schedule"], "done") << d.status_line();
  EXPECT_EQ(f["schedule_end"], "complete") << d.status_line();
  EXPECT_EQ(f["last_fault"], "none") << d.status_line();
  const schedule::Progress p = schedule::read_progress(o.rig.recording_dir + "/schedule/progress");
  std::vector<long long> expected(6);
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(schedule::plays_in(p.summary), expected);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}
