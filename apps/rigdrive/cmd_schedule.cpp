// `rigdrive schedule show|run|resume|stop`: durability schedules (SCHEDULE.toml, docs/schedule.md).
// show reads the schedule and its drives here and prints the plan with its duration (and, with
// the rig's configuration, checks it as the daemon will); run, resume and stop ask rigdrived,
// which reads the schedule and the drives itself and plays them on its own: the schedule goes on
// when the client goes. --wait follows it until it ends.

#include "command.hpp"

#include "rigdrive/link/control_client.hpp"
#include "rigdrive/link/control_messages.hpp"
#include "rigdrive/rig/rig_config_file.hpp"
#include "rigdrive/schedule/plan.hpp"
#include "rigdrive/schedule/schedule_check.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <thread>

namespace {

using rigdrive::link::ControlClient;
using rigdrive::link::ReplyWord;

struct ScheduleOptions {
  std::string file;
  std::string config;
  std::string socket = rigdrive::link::default_socket_path;
  bool wait = false;
};

int show(const ScheduleOptions& o) {
  const rigdrive::schedule::Schedule s = rigdrive::schedule::load_schedule(o.file);
  rigdrive::schedule::Plan plan = rigdrive::schedule::make_plan(s);
  rigdrive::schedule::measure_blocks(plan);
  std::optional<rigdrive::rig::RigConfig> rig;
  if (!o.config.empty()) rig = rigdrive::rig::load_rig_config(o.config);
  std::cout << rigdrive::schedule::describe(plan, s, rig ? &*rig : nullptr);
  if (!rig) return 0;
  if (const auto refusal = rigdrive::schedule::check_plan(plan, *rig)) {
    std::cout << refusal->message() << "\n";
    return 1;
  }
  std::cout << "every entry at its level, and every seam between plays, is within the rig's limits\n";
  return 0;
}

std::map<std::string, std::string> status_of(const std::string& socket) {
  ControlClient client(socket);
  std::map<std::string, std::string> fields;
  for (const auto& [k, v] : rigdrive::link::parse_fields(client.request("status"))) fields[k] = v;
  return fields;
}

// Follows the schedule until it ends; 0 when it completed.
int follow(const std::string& socket) {
  const bool tty = isatty(fileno(stderr)) != 0;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    auto f = status_of(socket);
    if (tty && f["schedule"] == "playing") {
      std::fprintf(stderr, "\rplay %s of %s (%s, repeat %s), %s s left   ", f["schedule_play"].c_str(), f["schedule_plays"].c_str(),
                   f["schedule_entry"].c_str(), f["schedule_repeat"].c_str(), f["schedule_remaining_s"].c_str());
    }
    if (f["schedule"] != "playing") {
      if (tty) std::fprintf(stderr, "\n");
      std::cout << "schedule " << f["schedule"] << ": " << f["schedule_plays_done"] << " of " << f["schedule_plays"]
                << " plays recorded (" << f["schedule_end"] << "), largest drift " << f["schedule_drift_max"] << "\n";
      return f["schedule"] == "done" ? 0 : 1;
    }
  }
}

int ask(const ScheduleOptions& o, const std::string& line) {
  ControlClient client(o.socket);
  const std::string reply = client.request(line);
  std::cout << reply << "\n";
  if (rigdrive::link::reply_word(reply) != ReplyWord::ok) return 1;
  return o.wait ? follow(o.socket) : 0;
}

rigdrive::cli::Runner setup(CLI::App& sub) {
  auto o = std::make_shared<ScheduleOptions>();
  sub.require_subcommand(1);
  CLI::App* show_cmd = sub.add_subcommand("show", "Print the plan, each entry's and the total duration");
  show_cmd->add_option("schedule", o->file, "schedule file (SCHEDULE.toml)")->required()->check(CLI::ExistingFile);
  show_cmd->add_option("-c,--config", o->config, "the rig's configuration (rigdrive.toml): add the ramps and check the plan");
  CLI::App* run_cmd = sub.add_subcommand("run", "Check the schedule, then have rigdrived play it from the start");
  run_cmd->add_option("schedule", o->file, "schedule file (SCHEDULE.toml), readable by the daemon")->required()->check(CLI::ExistingFile);
  CLI::App* resume_cmd = sub.add_subcommand("resume", "Go on with the interrupted schedule at the start of its interrupted play");
  CLI::App* stop_cmd = sub.add_subcommand("stop", "Stop the schedule: ramp out to hold; it can be resumed");
  for (CLI::App* c : {run_cmd, resume_cmd, stop_cmd}) c->add_option("--socket", o->socket, "rigdrived's control socket")->capture_default_str();
  for (CLI::App* c : {run_cmd, resume_cmd}) c->add_flag("--wait", o->wait, "follow the schedule until it ends (exit 0 when it completed)");
  return [o, show_cmd, run_cmd, resume_cmd]() {
    if (show_cmd->parsed()) return show(*o);
    if (run_cmd->parsed()) return ask(*o, "schedule run " + std::filesystem::absolute(o->file).lexically_normal().string());
    if (resume_cmd->parsed()) return ask(*o, "schedule resume");
    return ask(*o, "schedule stop");
  };
}

}  // namespace

RIGDRIVE_SUBCOMMAND("schedule", "Durability schedules: show the plan, run, resume or stop it on rigdrived", setup);
