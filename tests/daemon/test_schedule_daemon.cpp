// Durability schedules on rigdrived with the embedded simulated trailer: played as one
// continuous command to the end with one summary line per play, refused whole before anything
// moves when an entry at its level is beyond a limit, stopped and resumed, and, with the daemon
// as a real process, killed (SIGKILL) mid-play, restarted and resumed: every play of the plan is
// recorded exactly once.

#include "daemon_fixture.hpp"

#include "rigdrive/daemon/daemon.hpp"
#include "rigdrive/daemon/schedule_telemetry.hpp"
#include "rigdrive/link/control_client.hpp"
#include "rigdrive/link/control_protocol.hpp"
#include "rigdrive/schedule/play_summary.hpp"
#include "rigdrive/schedule/progress_file.hpp"
#include "rigdrive/telemetry/publisher.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <thread>

using namespace rigdrive;

namespace {

std::map<std::string, std::string> status_of(const std::string& socket) {
  std::map<std::string, std::string> f;
  for (const auto& [k, v] : link::parse_fields(link::ControlClient(socket).request("status"))) f[k] = v;
  return f;
}

// Polls the status until `done` holds for it or `seconds` pass; returns the last status.
template <typename Done>
std::map<std::string, std::string> wait_status(const std::string& socket, Done done, double seconds) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long long>(seconds * 1000));
  std::map<std::string, std::string> f;
  while (std::chrono::steady_clock::now() < give_up) {
    try {
      f = status_of(socket);
      if (done(f)) return f;
    } catch (const std::exception&) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return f;
}

long long field(const std::map<std::string, std::string>& f, const std::string& key) {
  const auto it = f.find(key);
  return it == f.end() || it->second.empty() ? -1 : std::stoll(it->second);
}

// `seconds` of the smooth drive, then `settle_s` at rest (the rig's response dies away).
signal::TimeHistory settled_drive(double seconds, double amplitude_m, double settle_s) {
  const signal::TimeHistory d = test::smooth_drive(seconds, amplitude_m);
  const auto extra = static_cast<Eigen::Index>(std::lround(settle_s * d.sample_rate()));
  signal::TimeHistory out({d.info(0), d.info(1)}, d.sample_rate(), d.samples() + extra);
  out.data().setZero();
  out.data().topRows(d.samples()) = d.data();
  return out;
}

// Two drives of the trailer rig beside a schedule of `repeats` cycles of: a twice, b once at
// level 0.5 joined in 0.2 s. Plays: 3 per cycle.
std::string write_schedule(const std::string& dir, long long repeats, double a_level = 1.0, double settle_s = 0.0,
                           const std::string& schedule_keys = "") {
  std::filesystem::create_directories(dir);
  io::Rpc3WriteOptions w;
  w.floating_point = true;
  w.date = "";
  io::write_rpc3(dir + "/a.drv", settled_drive(0.5, 0.01, settle_s), w);
  io::write_rpc3(dir + "/b.drv", settled_drive(0.5, 0.015, settle_s), w);
  const std::string path = dir + "/SCHEDULE.toml";
  std::ofstream(path) << "[schedule]\nrepeats = " << repeats << "\n" << schedule_keys << "[[entry]]\ndrive = \"a.drv\"\nrepeats = 2\nlevel = " << a_level
                      << "\n[[entry]]\ndrive = \"b.drv\"\nlevel = 0.5\njoin_s = 0.2\n";
  return path;
}

std::string summary_of(const std::string& progress) { return schedule::read_progress(progress).summary; }

// Each play of 0..n-1 exactly once, in order.
void expect_every_play_once(const std::vector<long long>& plays, long long n) {
  std::vector<long long> expected(static_cast<std::size_t>(n));
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(plays, expected);
}

}  // namespace

TEST(DaemonSchedule, PlaysTheWholePlanAsOneCommandWithASummaryLinePerPlay) {
  const daemon::DaemonOptions o = test::daemon_options("sched-all");
  daemon::Daemon d(o);
  d.start();
  // Each drive ends with 1.5 s at rest: every play of a starts with the rig at rest, so on the
  // simulator (which does not wear) a's response repeats and its drift is near 0.
  // Plays 0, 2 and 4 recorded in full, within a budget that only ever keeps the newest.
  const std::string path =
      write_schedule(o.rig.recording_dir + "-in", 2, 1.0, 1.5, "record_every = 2\nrecord_budget_mb = 0.000001\n");
  link::ControlClient client(d.socket_path());
  const std::string reply = client.request("schedule run " + path);
  ASSERT_EQ(reply.rfind("ok schedule started play=0 plays=6", 0), 0u) << reply;
  const auto f = wait_status(d.socket_path(), [](auto& s) { return s["schedule"] != "playing"; }, 60.0);
  EXPECT_EQ(f.at("schedule"), "done") << d.status_line();
  EXPECT_EQ(f.at("schedule_end"), "complete");
  EXPECT_EQ(f.at("state"), "IDLE");
  EXPECT_EQ(f.at("last_fault"), "none");
  EXPECT_EQ(field(f, "schedule_plays_done"), 6);
  // One arm for the whole schedule: a single continuous command, not six plays.
  const std::string progress = o.rig.recording_dir + "/schedule/progress";
  const schedule::Progress p = schedule::read_progress(progress);
  EXPECT_EQ(p.state, "done");
  EXPECT_EQ(p.next_play, 6);
  expect_every_play_once(schedule::plays_in(p.summary), 6);
  // The summary's drift: a's second play against its first on the deterministic simulator is
  // small; the first plays of a and b have none.
  std::ifstream in(p.summary);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("play,cycle,entry,drive,level,repeat,pass,samples,lost_ticks,end_utc,", 0), 0u) << header;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_NE(lines[2].find(",entry[1],b.drv,0.5,0,0,"), std::string::npos) << lines[2];
  // The largest of a line's <channel>_drift columns.
  std::vector<std::size_t> drift_columns;
  {
    std::istringstream h(header);
    std::string name;
    for (std::size_t i = 0; std::getline(h, name, ','); ++i) {
      if (name.size() > 6 && name.compare(name.size() - 6, 6, "_drift") == 0) drift_columns.push_back(i);
    }
  }
  ASSERT_EQ(drift_columns.size(), 2u) << header;
  const auto last_field = [&](const std::string& l) {
    std::vector<std::string> cells;
    std::istringstream c(l);
    std::string cell;
    while (std::getline(c, cell, ',')) cells.push_back(cell);
    double m = 0.0;
    for (const std::size_t i : drift_columns) m = std::max(m, std::stod(cells.at(i)));
    return m;
  };
  EXPECT_EQ(last_field(lines[0]), 0.0);
  EXPECT_EQ(last_field(lines[2]), 0.0);
  EXPECT_LT(last_field(lines[1]), 0.05) << lines[1];
  EXPECT_LT(last_field(lines[5]), 0.05) << lines[5];
  EXPECT_NE(lines[0].find(",409,0,"), std::string::npos) << "a's 409 samples (2 s at 204.8 Hz), no tick lost: " << lines[0];
  // The full records: the newest kept, the older two dropped, and the status says so.
  EXPECT_EQ(field(f, "schedule_records_dropped"), 2);
  const std::string dir = o.rig.recording_dir + "/schedule/";
  EXPECT_FALSE(std::filesystem::exists(dir + "play-0.rsp"));
  EXPECT_FALSE(std::filesystem::exists(dir + "play-2.rsp"));
  ASSERT_TRUE(std::filesystem::exists(dir + "play-4.rsp"));
  EXPECT_FALSE(std::filesystem::exists(dir + "play-1.rsp"));
  const io::Rpc3File record = io::read_rpc3(dir + "play-4.rsp");
  EXPECT_EQ(record.history.samples(), 409);
  ASSERT_EQ(record.history.channels(), 4);
  EXPECT_EQ(record.history.info(2).name, "LEFT_Z_COMMAND");
  EXPECT_EQ(record.header.get("RIGDRIVE_SCHEDULE_PLAY"), std::optional<std::string>("4"));
  // Play 4 is a's third play at level 1: its commands are a's samples (float32 in the file).
  const signal::TimeHistory a = io::read_rpc3(o.rig.recording_dir + "-in/a.drv").history;
  for (Eigen::Index k = 0; k < a.samples(); k += 50) EXPECT_NEAR(record.history(k, 2), a(k, 0), 1e-6) << k;
  // Progress on LCM: once a second while it played, and its end.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto published = d.memory_telemetry()->messages_on(daemon::schedule_channel);
  ASSERT_GE(published.size(), 5u);
  std::vector<rigdrive_lcm::schedule_t> m(published.size());
  for (std::size_t i = 0; i < published.size(); ++i) {
    ASSERT_GE(m[i].decode(published[i].bytes.data(), 0, static_cast<int>(published[i].bytes.size())), 0);
  }
  EXPECT_EQ(m.front().state, "playing");
  EXPECT_EQ(m.front().plays, 6);
  EXPECT_GT(m.front().remaining_s, m[m.size() - 2].remaining_s);
  EXPECT_EQ(m.back().state, "done");
  EXPECT_EQ(m.back().plays_done, 6);
  EXPECT_EQ(m.back().end_reason, "complete");
  EXPECT_EQ(m.back().schedule, path);
  d.request_shutdown();
  d.run();
  std::error_code ec;
  std::filesystem::remove_all(o.rig.recording_dir + "-in", ec);
}

TEST(DaemonSchedule, AnEntryBeyondALimitAtItsLevelIsRefusedBeforeAnythingMoves) {
  const daemon::DaemonOptions o = test::daemon_options("sched-refuse");
  daemon::Daemon d(o);
  d.start();
  // a at level 10: faster than the actuators' 1 m/s.
  const std::string path = write_schedule(o.rig.recording_dir + "-in", 1, 10.0);
  const std::string reply = link::ControlClient(d.socket_path()).request("schedule run " + path);
  EXPECT_EQ(reply.rfind("refused schedule refused: entry[0] (a.drv at level 10): drive refused: channel LEFT_Z, sample ", 0), 0u)
      << reply;
  EXPECT_NE(reply.find("limit max_velocity_m_s: value "), std::string::npos) << reply;
  const auto f = status_of(d.socket_path());
  EXPECT_EQ(f.at("state"), "IDLE");
  EXPECT_EQ(f.at("schedule"), "none");
  EXPECT_EQ(link::ControlClient(d.socket_path()).request("schedule run relative/S.toml").rfind("refused give the schedule's absolute path", 0), 0u);
  std::error_code ec;
  std::filesystem::remove_all(o.rig.recording_dir + "-in", ec);
}

TEST(DaemonSchedule, StopThenResumeGoesOnAtTheInterruptedPlay) {
  const daemon::DaemonOptions o = test::daemon_options("sched-stop");
  daemon::Daemon d(o);
  d.start();
  const std::string path = write_schedule(o.rig.recording_dir + "-in", 2);
  ASSERT_EQ(link::ControlClient(d.socket_path()).request("schedule run " + path).rfind("ok schedule started", 0), 0u);
  const auto mid = wait_status(d.socket_path(), [](auto& s) { return field(s, "schedule_plays_done") >= 2 && field(s, "schedule_sample") > 30; }, 60.0);
  ASSERT_GE(field(mid, "schedule_plays_done"), 2) << d.status_line();
  const std::string stopped = link::ControlClient(d.socket_path()).request("schedule stop");
  EXPECT_EQ(stopped.rfind("ok stop", 0), 0u) << stopped;
  const auto after = wait_status(d.socket_path(), [](auto& s) { return s["schedule"] != "playing" && s["state"] == "IDLE"; }, 10.0);
  EXPECT_EQ(after.at("schedule"), "interrupted") << d.status_line();
  EXPECT_EQ(after.at("schedule_end"), "stopped");
  const long long done_before = field(after, "schedule_plays_done");
  EXPECT_LT(done_before, 6);
  const std::string progress = o.rig.recording_dir + "/schedule/progress";
  EXPECT_EQ(schedule::read_progress(progress).next_play, done_before);
  const std::string resumed = link::ControlClient(d.socket_path()).request("schedule resume");
  EXPECT_EQ(resumed.rfind("ok schedule resumed play=" + std::to_string(done_before) + " plays=6", 0), 0u) << resumed;
  const auto end = wait_status(d.socket_path(), [](auto& s) { return s["schedule"] != "playing"; }, 60.0);
  EXPECT_EQ(end.at("schedule"), "done") << d.status_line();
  expect_every_play_once(schedule::plays_in(summary_of(progress)), 6);
  EXPECT_EQ(link::ControlClient(d.socket_path()).request("schedule resume").rfind("refused the schedule", 0), 0u);
  std::error_code ec;
  std::filesystem::remove_all(o.rig.recording_dir + "-in", ec);
}

TEST(DaemonSchedule, DriftBeyondDriftStopStopsTheSchedule) {
  const daemon::DaemonOptions o = test::daemon_options("sched-drift");
  daemon::Daemon d(o);
  d.start();
  // Without time to settle, a's second play starts while the rig still rings from its first: its
  // response differs from the first play's by about half its RMS, beyond drift_stop = 0.3.
  const std::string path = write_schedule(o.rig.recording_dir + "-in", 2, 1.0, 0.0, "drift_warning = 0.1\ndrift_stop = 0.3\n");
  ASSERT_EQ(link::ControlClient(d.socket_path()).request("schedule run " + path).rfind("ok schedule started", 0), 0u);
  const auto f = wait_status(d.socket_path(), [](auto& s) { return s["schedule"] != "playing" && s["state"] == "IDLE"; }, 30.0);
  EXPECT_EQ(f.at("schedule"), "interrupted") << d.status_line();
  EXPECT_EQ(f.at("schedule_end"), "drift");
  EXPECT_EQ(field(f, "schedule_plays_done"), 2);
  EXPECT_GT(std::stod(f.at("schedule_drift_max")), 0.3);
  EXPECT_EQ(field(f, "schedule_warnings"), 1);
  std::error_code ec;
  std::filesystem::remove_all(o.rig.recording_dir + "-in", ec);
}

TEST(DaemonSchedule, AFaultInterruptsItAndAfterResetItResumesAtThatPlay) {
  const daemon::DaemonOptions o = test::daemon_options("sched-fault");
  daemon::Daemon d(o);
  d.start();
  const std::string path = write_schedule(o.rig.recording_dir + "-in", 2);
  ASSERT_EQ(link::ControlClient(d.socket_path()).request("schedule run " + path).rfind("ok schedule started", 0), 0u);
  wait_status(d.socket_path(), [](auto& s) { return field(s, "schedule_plays_done") >= 1 && field(s, "schedule_sample") > 30; }, 30.0);
  EXPECT_EQ(link::ControlClient(d.socket_path()).request("estop").rfind("ok estop", 0), 0u);
  const auto f = wait_status(d.socket_path(), [](auto& s) { return s["schedule"] != "playing"; }, 10.0);
  EXPECT_EQ(f.at("schedule"), "interrupted") << d.status_line();
  EXPECT_EQ(f.at("schedule_end"), "fault_estop");
  EXPECT_EQ(f.at("state"), "FAULT");
  EXPECT_EQ(link::ControlClient(d.socket_path()).request("schedule resume").rfind("refused cannot arm in state FAULT", 0), 0u);
  EXPECT_EQ(link::ControlClient(d.socket_path()).request("reset").rfind("ok reset", 0), 0u);
  const std::string resumed = link::ControlClient(d.socket_path()).request("schedule resume");
  EXPECT_EQ(resumed.rfind("ok schedule resumed play=" + f.at("schedule_plays_done"), 0), 0u) << resumed;
  const auto end = wait_status(d.socket_path(), [](auto& s) { return s["schedule"] != "playing"; }, 30.0);
  EXPECT_EQ(end.at("schedule"), "done") << d.status_line();
  expect_every_play_once(schedule::plays_in(summary_of(o.rig.recording_dir + "/schedule/progress")), 6);
  std::error_code ec;
  std::filesystem::remove_all(o.rig.recording_dir + "-in", ec);
}

namespace {

const std::string rig_toml = test::trailer_rig_toml("lockstep");

pid_t start_daemon(const daemon::DaemonOptions& o, const std::string& config, const std::string& log) {
  const std::string bin = std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrived";
  const pid_t child = ::fork();
  if (child == 0) {
    if (std::freopen(log.c_str(), "a", stderr) == nullptr) ::_exit(126);
    ::execl(bin.c_str(), bin.c_str(), "--sim", "--no-lcm", "--no-mlock", "--any-user", "-c", config.c_str(), "--socket",
            o.rig.socket_path.c_str(), "--recording-dir", o.rig.recording_dir.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return child;
}

}  // namespace

TEST(DaemonSchedule, SigkillMidPlayRestartResumeRecordsEveryPlayExactlyOnce) {
  const daemon::DaemonOptions o = test::daemon_options("sched-kill");
  const std::string config = o.rig.recording_dir + ".toml";
  const std::string log = o.rig.recording_dir + ".log";
  std::ofstream(config) << rig_toml;
  const std::string path = write_schedule(o.rig.recording_dir + "-in", 3);  // 9 plays
  pid_t child = start_daemon(o, config, log);
  ASSERT_NE(test::client_when_up(o.rig.socket_path), nullptr);
  const std::string reply = link::ControlClient(o.rig.socket_path).request("schedule run " + path);
  ASSERT_EQ(reply.rfind("ok schedule started", 0), 0u) << reply;
  // Mid-play, a few plays in.
  const auto mid = wait_status(o.rig.socket_path, [](auto& s) { return field(s, "schedule_plays_done") >= 3 && field(s, "schedule_sample") > 40; }, 60.0);
  ASSERT_GE(field(mid, "schedule_plays_done"), 3);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const std::string progress = o.rig.recording_dir + "/schedule/progress";
  const std::vector<long long> before = schedule::plays_in(summary_of(progress));
  EXPECT_GE(before.size(), 3u);
  EXPECT_LT(before.size(), 9u);
  child = start_daemon(o, config, log);
  ASSERT_NE(test::client_when_up(o.rig.socket_path), nullptr);
  EXPECT_EQ(status_of(o.rig.socket_path).at("schedule"), "interrupted");
  const std::string resumed = link::ControlClient(o.rig.socket_path).request("schedule resume");
  EXPECT_EQ(resumed.rfind("ok schedule resumed play=" + std::to_string(before.size()) + " plays=9", 0), 0u) << resumed;
  const auto end = wait_status(o.rig.socket_path, [](auto& s) { return s["schedule"] != "playing"; }, 60.0);
  EXPECT_EQ(end.at("schedule"), "done");
  expect_every_play_once(schedule::plays_in(summary_of(progress)), 9);
  ::kill(child, SIGTERM);
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::error_code ec;
  std::filesystem::remove_all(o.rig.recording_dir + "-in", ec);
  std::filesystem::remove_all(o.rig.recording_dir, ec);
  std::filesystem::remove(config, ec);
  std::filesystem::remove(log, ec);
}
