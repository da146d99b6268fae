// The daemon's answers are the RT loop's word: a stalled loop answers a timeout (never "ok"),
// two clients at once each get the outcome of their own request, and reset clears last_fault.

#include "daemon_fixture.hpp"

#include "rigdrive/link/control_client.hpp"
#include "rigdrive/link/control_messages.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

using namespace rigdrive;

namespace {

std::string ask(const daemon::Daemon& d, const std::string& line) {
  return link::ControlClient(d.socket_path()).request(line);
}

}  // namespace

TEST(DaemonAnswers, AStalledLoopAnswersTimeoutNotOk) {
  daemon::DaemonOptions o = test::daemon_options("stall");
  o.answer_timeout = std::chrono::milliseconds(300);
  daemon::Daemon d(o);
  d.start();
  d.hold_rt_loop_for_test(true);
  for (const char* verb : {"estop", "stop", "reset"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string reply = ask(d, verb);
    const auto waited = std::chrono::steady_clock::now() - t0;
    EXPECT_EQ(reply.rfind("timeout no answer from the real-time loop in 300 ms (state IDLE)", 0), 0U) << reply;
    EXPECT_EQ(link::reply_word(reply), link::ReplyWord::timeout);
    EXPECT_GE(waited, std::chrono::milliseconds(300)) << verb;
    EXPECT_LT(waited, std::chrono::milliseconds(2000)) << verb;
  }
  // A play cannot arm either; it is refused with the same words, not left hanging.
  const auto r = link::ControlClient(d.socket_path()).play(test::drive_bytes(test::smooth_drive(0.5)));
  EXPECT_TRUE(r.refused);
  EXPECT_EQ(r.reply.rfind("timeout no answer from the real-time loop", 0), 0U) << r.reply;
  // The queued requests are carried out, in order, when the loop resumes: the estop latches
  // FAULT, the stop is refused there, the reset clears it, and the play's arm is undone in the
  // same tick by the disarm queued behind it (the client was told it is not played).
  d.hold_rt_loop_for_test(false);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // the nodes' own estop reaction: 0.5 s
  const std::string status = ask(d, "status");
  EXPECT_NE(status.find("state=IDLE"), std::string::npos) << status;
  EXPECT_NE(status.find("faults=1 "), std::string::npos) << "the estop was carried out, nothing else: " << status;
  // A play after the stall arms, plays and ends normally.
  const auto after = link::ControlClient(d.socket_path()).play(test::drive_bytes(test::smooth_drive(0.5)));
  EXPECT_EQ(after.reply.rfind("done ok", 0), 0U) << after.reply;
}

// The CLI as the operator runs it: `rigdrive estop` exits 0 on the loop's word, 1 on a timeout.
TEST(DaemonAnswers, TheCliExitsOneWhenTheLoopDoesNotAnswer) {
  daemon::DaemonOptions o = test::daemon_options("cli");
  o.answer_timeout = std::chrono::milliseconds(200);
  daemon::Daemon d(o);
  d.start();
  const std::string out = o.rig.recording_dir + ".out";
  const auto run = [&](const std::string& verb) {
    const std::string cmd = std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive " + verb + " --socket " + d.socket_path() +
                            " >" + out + " 2>&1";
    const int status = std::system(cmd.c_str());
    std::stringstream text;
    text << std::ifstream(out).rdbuf();
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str());
  };
  d.hold_rt_loop_for_test(true);
  const auto [stalled_rc, stalled] = run("estop");
  EXPECT_EQ(stalled_rc, 1) << stalled;
  EXPECT_EQ(stalled.rfind("timeout no answer from the real-time loop in 200 ms (state IDLE)", 0), 0U) << stalled;
  d.hold_rt_loop_for_test(false);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the queued estop is carried out
  const auto [refused_rc, refused] = run("stop");
  EXPECT_EQ(refused_rc, 1) << refused;
  EXPECT_EQ(refused, "refused stop is not allowed in state FAULT\n");
  const auto [ok_rc, ok] = run("estop");
  EXPECT_EQ(ok_rc, 0) << ok;
  EXPECT_EQ(ok, "ok estop state=FAULT\n");
  std::filesystem::remove(out);
}

TEST(DaemonAnswers, TwoClientsAtOnceEachGetTheirOwnOutcome) {
  daemon::DaemonOptions o = test::daemon_options("two");
  o.answer_timeout = std::chrono::milliseconds(3000);
  daemon::Daemon d(o);
  d.start();
  for (int round = 0; round < 5; ++round) {
    // Both requests reach the RT loop in the same tick: the stop (IDLE or FAULT: refused) and the
    // estop (always done). A refusal counter shared by both would make the estop look refused.
    d.hold_rt_loop_for_test(true);
    auto stop = std::async(std::launch::async, [&] { return ask(d, "stop"); });
    auto estop = std::async(std::launch::async, [&] { return ask(d, "estop"); });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    d.hold_rt_loop_for_test(false);
    const std::string s = stop.get();
    const std::string e = estop.get();
    EXPECT_EQ(s.rfind("refused stop is not allowed in state ", 0), 0U) << s;
    EXPECT_EQ(e, "ok estop state=FAULT") << e;
    EXPECT_EQ(ask(d, "reset"), "ok reset state=IDLE");
  }
}

TEST(DaemonAnswers, ResetClearsLastFault) {
  daemon::Daemon d(test::daemon_options("lastfault"));
  d.start();
  EXPECT_EQ(ask(d, "estop"), "ok estop state=FAULT");
  EXPECT_NE(ask(d, "status").find("last_fault=estop"), std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // the nodes' own estop reaction: 0.5 s
  EXPECT_EQ(ask(d, "reset"), "ok reset state=IDLE");
  EXPECT_NE(ask(d, "status").find("last_fault=none"), std::string::npos);
  const auto r = link::ControlClient(d.socket_path()).play(test::drive_bytes(test::smooth_drive(0.5)));
  EXPECT_EQ(r.reply.rfind("done ok", 0), 0U) << r.reply;
  EXPECT_NE(r.reply.find(" last_fault=none"), std::string::npos) << r.reply;
}
