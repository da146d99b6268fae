// Response levels through rigdrived's control socket, as `rigdrive play` sees them: an abort
// level reached ends the play "done fault" with last_fault=response_abort naming the channel, the
// drive sample and the value, which the returned response confirms; the status line says the
// same; the fault goes out on LCM. A warning level reached plays to the end, each warning a line
// of the result (checked against the returned response) and a warning_t on LCM.

#include "daemon_fixture.hpp"

#include "rigdrive/daemon/telemetry_messages.hpp"
#include "rigdrive/link/control_messages.hpp"
#include "rigdrive/sim/plant.hpp"
#include "rigdrive/telemetry/publisher.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace rigdrive;

namespace {

std::map<std::string, std::string> fields(const std::string& line) {
  std::map<std::string, std::string> m;
  for (const auto& [k, v] : link::parse_fields(line)) m[k] = v;
  return m;
}

// A level half the peak of the left spindle's response to `drive`, from the plant run offline.
double half_peak_left(const signal::TimeHistory& drive) {
  sim::TrailerAxle plant{sim::TrailerParams{}};
  return 0.5 * sim::simulate(plant, drive).channel(0).cwiseAbs().maxCoeff();
}

// Waits (5 s at most) until the daemon's memory telemetry holds `n` messages on `channel`.
std::vector<telemetry::PublishedMessage> wait_for_messages(daemon::Daemon& d, const char* channel, std::size_t n) {
  for (int i = 0; i < 500; ++i) {
    auto m = d.memory_telemetry()->messages_on(channel);
    if (m.size() >= n) return m;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return d.memory_telemetry()->messages_on(channel);
}

}  // namespace

TEST(DaemonResponseLimits, AbortLevelEndsThePlayInAFaultNamingChannelSampleValue) {
  const auto drive = test::smooth_drive(3.0);
  daemon::DaemonOptions o = test::daemon_options("abort");
  const double level = half_peak_left(drive);
  o.rig.responses[0].abort_level = level;
  const std::string name = o.rig.responses[0].name;
  daemon::Daemon d(o);
  d.start();
  link::ControlClient client(d.socket_path());
  const auto r = client.play(test::drive_bytes(drive));
  ASSERT_FALSE(r.refused) << r.reply;
  ASSERT_EQ(r.reply.rfind("done fault ", 0), 0U) << r.reply;
  auto f = fields(r.reply);
  EXPECT_EQ(f["last_fault"], "response_abort") << r.reply;
  EXPECT_EQ(f["last_fault_channel"], name) << r.reply;
  EXPECT_EQ(f["last_fault_unit"], "m/s^2") << r.reply;
  EXPECT_EQ(f["last_fault_limit"], link::exact_text(level)) << r.reply;
  EXPECT_EQ(f["warnings"], "0") << r.reply;
  ASSERT_FALSE(f["last_fault_sample"].empty()) << r.reply;
  const long long sample = std::stoll(f["last_fault_sample"]);
  const double value = std::stod(f["last_fault_value"]);
  EXPECT_GT(std::fabs(value), level) << r.reply;
  // The returned response (the play window) ends at the aborted sample, which holds that value;
  // every sample before it is within the level (abort_count 1).
  const io::Rpc3File rsp = io::read_rpc3_from_memory(r.file);
  const Eigen::Index ch = rsp.history.find_channel(name);
  ASSERT_GE(ch, 0);
  ASSERT_EQ(rsp.history.samples(), sample + 1) << r.reply;
  EXPECT_EQ(static_cast<float>(rsp.history(sample, ch)), static_cast<float>(value)) << r.reply;
  for (Eigen::Index k = 0; k < sample; ++k) ASSERT_LE(std::fabs(rsp.history(k, ch)), level) << k;
  EXPECT_EQ(std::stoll(f["missing"]), drive.samples() - sample - 1) << r.reply;
  // The status line says the same, until a reset.
  const auto status = fields(client.request("status"));
  EXPECT_EQ(status.at("state"), "FAULT");
  EXPECT_EQ(status.at("last_fault"), "response_abort");
  EXPECT_EQ(status.at("last_fault_channel"), name);
  EXPECT_EQ(status.at("last_fault_sample"), std::to_string(sample));
  // On LCM: the fault with its cause, channel and value.
  const auto faults = wait_for_messages(d, telemetry::fault_channel, 1);
  ASSERT_EQ(faults.size(), 1U);
  rigdrive_lcm::fault_t m;
  ASSERT_GE(m.decode(faults[0].bytes.data(), 0, static_cast<int>(faults[0].bytes.size())), 0);
  EXPECT_EQ(m.cause, "response_abort");
  EXPECT_EQ(m.channel, 1);
  EXPECT_EQ(static_cast<float>(m.value), static_cast<float>(value));
  EXPECT_EQ(m.limit, level);
  EXPECT_EQ(client.request("reset").rfind("ok", 0), 0U);
  EXPECT_EQ(fields(client.request("status")).at("last_fault"), "none");
}

TEST(DaemonResponseLimits, WarningLevelPlaysToTheEndListingEachWarning) {
  const auto drive = test::smooth_drive(3.0);
  daemon::DaemonOptions o = test::daemon_options("warn");
  const double level = half_peak_left(drive);
  o.rig.responses[0].warning_level = level;
  o.rig.responses[0].warning_count = 2;
  const std::string name = o.rig.responses[0].name;
  daemon::Daemon d(o);
  d.start();
  link::ControlClient client(d.socket_path());
  const auto r = client.play(test::drive_bytes(drive));
  ASSERT_FALSE(r.refused) << r.reply;
  ASSERT_EQ(r.reply.rfind("done ok ", 0), 0U) << r.reply;
  auto f = fields(r.reply);
  EXPECT_EQ(f["last_fault"], "none");
  ASSERT_FALSE(r.warnings.empty()) << r.reply;
  EXPECT_EQ(f["warnings"], std::to_string(r.warnings.size())) << r.reply;
  const io::Rpc3File rsp = io::read_rpc3_from_memory(r.file);
  ASSERT_EQ(rsp.history.samples(), drive.samples());
  const Eigen::Index ch = rsp.history.find_channel(name);
  for (const std::string& line : r.warnings) {
    auto w = fields(line);
    EXPECT_EQ(w["channel"], name) << line;
    EXPECT_EQ(w["level"], link::exact_text(level)) << line;
    EXPECT_EQ(w["unit"], "m/s^2") << line;
    if (w["sample"].empty()) continue;  // a warning in a ramp has no drive sample
    const long long k = std::stoll(w["sample"]);
    // The sample that completed the count of 2: it and the one before are beyond the level.
    EXPECT_EQ(static_cast<float>(rsp.history(k, ch)), std::stof(w["value"])) << line;
    EXPECT_GT(std::fabs(rsp.history(k, ch)), level) << line;
    ASSERT_GE(k, 1) << line;
    EXPECT_GT(std::fabs(rsp.history(k - 1, ch)), level) << line;
  }
  EXPECT_EQ(fields(client.request("status")).at("response_warnings"), std::to_string(r.warnings.size()));
  const auto published = wait_for_messages(d, telemetry::warning_channel, r.warnings.size());
  ASSERT_EQ(published.size(), r.warnings.size());
  rigdrive_lcm::warning_t m;
  ASSERT_GE(m.decode(published[0].bytes.data(), 0, static_cast<int>(published[0].bytes.size())), 0);
  EXPECT_EQ(m.name, name);
  EXPECT_EQ(m.channel, 1);
  EXPECT_EQ(m.level, level);
  EXPECT_EQ(m.count, 2);
  EXPECT_GT(std::fabs(m.value), level);
}
