#include "rigdrive/daemon/daemon.hpp"

#include "rigdrive/can/socketcan_bus.hpp"
#include "rigdrive/daemon/control_server.hpp"
#include "rigdrive/daemon/fault_fields.hpp"
#include "rigdrive/daemon/play_job.hpp"
#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/daemon/request_board.hpp"
#include "rigdrive/daemon/rt_driver.hpp"
#include "rigdrive/daemon/schedule_job.hpp"
#include "rigdrive/daemon/schedule_telemetry.hpp"
#include "rigdrive/daemon/systemd_notify.hpp"
#include "rigdrive/daemon/telemetry_messages.hpp"
#include "rigdrive/link/control_messages.hpp"
#include "rigdrive/link/control_protocol.hpp"
#include "rigdrive/link/limits_reply.hpp"
#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/rig/drive_check.hpp"
#include "rigdrive/rt/wakeup.hpp"
#include "rigdrive/telemetry/publisher.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>
#include <variant>

namespace rigdrive::daemon {

namespace {
void log_line(const std::string& s) { std::cerr << s << std::endl; }
}  // namespace

struct Daemon::Impl {
  DaemonOptions opt;
  std::chrono::milliseconds answer_timeout{1000};
  // Bus and rig.
  std::unique_ptr<can::Bus> host_bus;
  std::shared_ptr<void> bus_keep_alive;  // the other end, when it lives in this process
  std::unique_ptr<can::PlaybackSession> session;
  // RT side and what it hands on; the consumers sleep until the loop wakes them.
  rt::Handoff<TickRecord> records{16384};
  rt::Handoff<TickRecord> telemetry_records{16384};
  rt::Handoff<FaultEvent> faults{256};
  rt::Handoff<FaultEvent> telemetry_faults{256};
  rt::Handoff<RequestOutcome> outcomes{256};
  rt::Wakeup recorder_wakeup, telemetry_wakeup;
  std::unique_ptr<PlaybackEngine> engine;
  std::unique_ptr<RequestBoard> board;
  std::unique_ptr<RtDriver> driver;
  std::unique_ptr<rt::PeriodicLoop> loop;
  // Telemetry.
  std::unique_ptr<telemetry::Publisher> publisher;
  telemetry::MemoryPublisher* memory = nullptr;
  std::atomic<std::uint64_t> publish_failures{0};
  // Threads.
  std::atomic<bool> shutdown{false};
  std::atomic<bool> threads_stop{false};
  std::thread recorder_thread, telemetry_thread;
  std::unique_ptr<ControlServer> server;
  std::unique_ptr<PlayJob> job;  // the one play slot
  std::unique_ptr<ScheduleJob> schedule;  // the durability schedule beside it

  explicit Impl(DaemonOptions o) : opt(std::move(o)) {
    // Two ticks (one to take the request, one to publish) of the slowest tick the pacing allows,
    // with room for a loaded machine; never under a second unless the options say so.
    const double tick_s = opt.rig.pacing == rig::Pacing::lockstep ? opt.rig.period_s() + opt.rig.lockstep_timeout_s : opt.rig.period_s();
    const auto derived = std::chrono::milliseconds(static_cast<long long>(std::ceil(4.0 * tick_s * 1000.0)));
    answer_timeout = opt.answer_timeout.count() > 0 ? opt.answer_timeout : std::max(std::chrono::milliseconds(1000), derived);
  }

  std::uint64_t overflows() const {
    return records.overflows() + telemetry_records.overflows() + faults.overflows() + telemetry_faults.overflows() +
           outcomes.overflows();
  }

  void recorder_main() {
    while (!threads_stop.load()) {
      recorder_wakeup.wait_for(std::chrono::milliseconds(100));
      TickRecord r;
      while (records.pop(r)) {
        job->add(r);
        schedule->add(r);
      }
      RequestOutcome o;
      while (outcomes.pop(o)) board->deliver(o);
      FaultEvent f;
      while (faults.pop(f)) {
        // describe() knows numbers only; the log names the channel as the configuration does.
        const bool named = f.channel >= 1 && f.channel <= opt.rig.responses.size();
        log_line("rigdrived: " + describe(f) + (named ? " (" + opt.rig.responses[f.channel - 1U].name + ")" : ""));
        telemetry_faults.push(f);
      }
    }
  }

  // RIGDRIVE_SCHEDULE: once a second while a schedule plays, once more when it has ended.
  void publish_schedule(std::string& last_state) {
    const ScheduleSnapshot s = schedule->snapshot();
    if (s.from_progress_file || (s.state != "playing" && s.state == last_state)) return;
    last_state = s.state;
    if (!publisher->publish(schedule_channel, encode_lcm(to_message(s, wall_utime_us())))) ++publish_failures;
  }

  void telemetry_main() {
    auto next_status = std::chrono::steady_clock::now();
    int status_count = 0;
    std::string schedule_state = "none";
    while (!threads_stop.load()) {
      const auto until_status =
          std::chrono::duration_cast<std::chrono::milliseconds>(next_status - std::chrono::steady_clock::now());
      telemetry_wakeup.wait_for(std::clamp(until_status, std::chrono::milliseconds(0), std::chrono::milliseconds(100)));
      TickRecord r;
      while (telemetry_records.pop(r)) {
        if (!publisher->publish(telemetry::sample_channel, encode_lcm(to_message(r)))) ++publish_failures;
        if (r.response_warning != 0) {
          for (const auto& w : warnings_of(r, opt.rig)) {
            if (!publisher->publish(telemetry::warning_channel, encode_lcm(w))) ++publish_failures;
          }
        }
      }
      FaultEvent f;
      while (telemetry_faults.pop(f)) {
        if (!publisher->publish(telemetry::fault_channel, encode_lcm(to_message(f, wall_utime_us())))) ++publish_failures;
      }
      if (std::chrono::steady_clock::now() >= next_status) {
        next_status += std::chrono::milliseconds(100);
        StatusInputs s;
        s.engine = &engine->status();
        s.timing = loop->stats().summary();
        s.handoff_overflows = overflows();
        s.sched_fifo = loop->setup().fifo;
        s.memory_locked = loop->setup().memory_locked;
        if (!publisher->publish(telemetry::status_channel, encode_lcm(to_message(s, wall_utime_us())))) ++publish_failures;
        if (++status_count % 10 == 0) publish_schedule(schedule_state);
      }
    }
  }

  PlaybackState state() const { return engine->status().state.load(); }
  std::string state_name() const { return std::string(to_string(state())); }

  std::string status_line() const {
    const EngineStatus& e = engine->status();
    const rt::TimingSummary t = loop->stats().summary();
    std::ostringstream out;
    out.precision(4);
    out << "status state=" << to_string(e.state.load()) << " tick=" << e.tick.load()
        << " drive_index=" << e.drive_index.load() << " drive_samples=" << e.drive_samples.load()
        << " ticks=" << e.ticks.load() << " lost_ticks=" << e.lost_ticks.load() << " faults=" << e.faults.load()
        << last_fault_fields(e, opt.rig) << " response_warnings=" << e.response_warnings.load() << " overruns=" << t.overruns
        << " skipped=" << t.skipped_periods << " overflows=" << overflows()
        << " latency_p50_us=" << t.latency_p50_us << " latency_p99_us=" << t.latency_p99_us
        << " latency_max_us=" << t.latency_max_us << " fifo=" << (loop->setup().fifo ? 1 : 0)
        << " mlock=" << (loop->setup().memory_locked ? 1 : 0) << " interface=" << host_bus->name()
        << " rate_hz=" << link::exact_text(opt.rig.sample_rate_hz) << " actuators=" << opt.rig.actuators.size()
        << " responses=" << opt.rig.responses.size() << schedule->status_fields();
    return out.str();
  }

  std::string simple_request(RequestKind kind) {
    std::string failure;
    const std::optional<RequestOutcome> o = board->ask(kind, nullptr, answer_timeout, failure);
    return o ? reply_to(*o) : failure;
  }

  std::string schedule_request(const std::string& argument) {
    if (argument.rfind("run ", 0) == 0) return schedule->run(argument.substr(4));
    if (argument == "resume") return schedule->resume();
    if (argument == "stop") return schedule->stop();
    return "refused usage: schedule run <absolute path> | schedule resume | schedule stop";
  }

  // At start, not at the first playback: a recording directory that cannot be written is a
  // configuration error the operator must see before the rig moves.
  void prepare_recording_dir() const {
    const std::string& dir = opt.rig.recording_dir;
    if (dir.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || ::access(dir.c_str(), W_OK) != 0) {
      throw std::runtime_error("recording directory " + dir + " cannot be " + (ec ? "created: " + ec.message() : "written") +
                               " (set recording.directory in the configuration, or give the daemon's user the "
                               "directory; the unit's StateDirectory=rigdrive provides /var/lib/rigdrive)");
    }
  }

  // One admitted client, until it hangs up.
  void serve(link::LineChannel& ch) {
    while (auto line = ch.read_line()) {
      const auto parsed = link::parse_request(*line);
      if (const auto* refusal = std::get_if<std::string>(&parsed)) {
        ch.send_line(*refusal);
        // A bad play line leaves its bytes unread: nothing after it can be read as lines.
        if (line->rfind("play", 0) == 0) return;
        continue;
      }
      const link::ControlRequest& r = std::get<link::ControlRequest>(parsed);
      switch (r.verb) {
        case link::Verb::status: ch.send_line(status_line()); break;
        case link::Verb::limits: ch.send_line(link::limits_reply(opt.rig)); break;
        case link::Verb::play:
          if (!job->play(ch, r.drive_bytes)) return;
          break;
        case link::Verb::stop: ch.send_line(simple_request(RequestKind::stop)); break;
        case link::Verb::estop: ch.send_line(simple_request(RequestKind::estop)); break;
        case link::Verb::reset: ch.send_line(simple_request(RequestKind::reset)); break;
        case link::Verb::disarm: ch.send_line(simple_request(RequestKind::disarm)); break;
        case link::Verb::schedule: ch.send_line(schedule_request(r.argument)); break;
      }
    }
  }
};

Daemon::Daemon(DaemonOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  rig::validate(impl_->opt.rig);
}

Daemon::~Daemon() {
  if (!impl_) return;
  Impl& d = *impl_;
  d.threads_stop = true;
  // The loop first: once it is joined no drive is read any more, so the play jobs may let theirs go.
  if (d.loop) {
    d.loop->request_stop();
    d.loop->join();
  }
  if (d.job) d.job->abandon();
  if (d.schedule) d.schedule->abandon();
  if (d.server) d.server->stop();
  d.recorder_wakeup.signal();
  d.telemetry_wakeup.signal();
  if (d.recorder_thread.joinable()) d.recorder_thread.join();
  if (d.telemetry_thread.joinable()) d.telemetry_thread.join();
  d.bus_keep_alive.reset();
}

void Daemon::start() {
  Impl& d = *impl_;
  const rig::RigConfig& rig = d.opt.rig;
  // The socket first: a second daemon on a live socket must not touch the rig at all.
  ControlServerOptions so;
  so.socket_path = rig.socket_path;
  so.group = rig.socket_group;
  so.group_check = d.opt.socket_group_check;
  so.max_clients = d.opt.max_clients;
  so.send_stall_limit = d.opt.send_stall_limit;
  d.server = std::make_unique<ControlServer>(so, [&d](link::LineChannel& ch) { d.serve(ch); }, log_line);
  d.server->bind();
  can::RigBus bus;
  if (d.opt.open_bus) {
    bus = d.opt.open_bus(rig);
  } else {
    can::SocketCanOptions co;
    co.interface = rig.can_interface;
    co.filters = can::host_filters();
    bus.host = std::make_unique<can::SocketCanBus>(co);
  }
  d.host_bus = std::move(bus.host);
  d.bus_keep_alive = std::move(bus.keep_alive);
  can::SessionConfig session = session_config(rig);
  if (bus.answers_in_process) {
    // The other end answers late on a loaded machine (can/rig_bus.hpp): wait for it.
    rig::RigConfig waiting = rig;
    waiting.pacing = rig::Pacing::lockstep;
    session = session_config(waiting);
    session.node_heartbeat_timeout += bus.heartbeat_slack;
    if (rig.pacing == rig::Pacing::realtime) {
      log_line("rigdrived: --sim waits up to lockstep_timeout_s for the simulator's answers (lockstep), whatever "
               "playback.pacing says");
    }
  }
  d.prepare_recording_dir();
  d.session = std::make_unique<can::PlaybackSession>(*d.host_bus, session);
  if (d.opt.use_lcm) {
    d.publisher = std::make_unique<telemetry::LcmPublisher>(rig.lcm_url);
  } else {
    auto mem = std::make_unique<telemetry::MemoryPublisher>();
    d.memory = mem.get();
    d.publisher = std::move(mem);
  }
  d.engine = std::make_unique<PlaybackEngine>(rig, *d.session, &d.records, &d.telemetry_records, &d.faults, &d.outcomes);
  d.board = std::make_unique<RequestBoard>(*d.engine);
  d.job = std::make_unique<PlayJob>(rig, *d.board, d.engine->status(), d.answer_timeout, log_line);
  d.schedule = std::make_unique<ScheduleJob>(rig, *d.board, d.engine->status(), d.answer_timeout, log_line);
  d.driver = std::make_unique<RtDriver>(*d.engine, std::vector<rt::Wakeup*>{&d.recorder_wakeup, &d.telemetry_wakeup});
  d.loop = std::make_unique<rt::PeriodicLoop>(loop_options(rig, d.opt.lock_memory), *d.driver);
  d.recorder_thread = std::thread([&d] { d.recorder_main(); });
  d.telemetry_thread = std::thread([&d] { d.telemetry_main(); });
  d.loop->start();
  for (const std::string& m : d.loop->setup().messages) log_line("rigdrived: " + m);  // said once
  d.server->start();
  log_line("rigdrived: ready on " + d.host_bus->name() + " at " + std::to_string(rig.sample_rate_hz) +
           " Hz, control socket " + rig.socket_path);
  systemd::notify_ready("IDLE on " + d.host_bus->name());
}

void Daemon::request_shutdown() noexcept { impl_->shutdown.store(true); }

int Daemon::run() {
  Impl& d = *impl_;
  const auto watchdog = systemd::watchdog_interval();
  const auto stall_ns = static_cast<std::int64_t>(d.opt.rig.watchdog_stall_s * 1e9);
  // WATCHDOG=1 only while the RT loop really ticks: a stalled loop lets systemd restart us. It
  // keeps running while we stop: without it during the ramp-out systemd would abort us mid-ramp
  // (found by the release test with ramp_out_s = 1 s and WatchdogSec=2).
  const auto feed_watchdog = [&] {
    if (watchdog.count() > 0 && rt::monotonic_now_ns() - d.loop->last_wake_ns() < stall_ns) systemd::notify_watchdog();
  };
  auto next_status = std::chrono::steady_clock::now();
  PlaybackState last_state = PlaybackState::idle;
  while (!d.shutdown.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    feed_watchdog();
    const PlaybackState s = d.engine->status().state.load();
    if (s != last_state || std::chrono::steady_clock::now() >= next_status) {
      last_state = s;
      next_status = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      systemd::notify_status(std::string(to_string(s)) + ", tick " + std::to_string(d.engine->status().tick.load()) +
                             ", faults " + std::to_string(d.engine->status().faults.load()));
    }
  }
  d.job->refuse_new();
  d.schedule->refuse_new();
  systemd::notify_stopping("ramping out");
  log_line("rigdrived: stopping");
  // Waits in 20 ms slices until `done` or `timeout`, feeding the watchdog.
  const auto wait_feeding = [&](auto done, std::chrono::milliseconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    while (!done() && std::chrono::steady_clock::now() < give_up) {
      feed_watchdog();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  };
  // Ramp out first; a playing job then finishes its recording and sends it.
  if (rules(d.engine->status().state.load()).moving) d.engine->request({RequestKind::stop, nullptr});
  wait_feeding([&] { return !rules(d.engine->status().state.load()).moving; },
               std::chrono::milliseconds(static_cast<long long>((d.opt.rig.ramp_out_s + 2.0) * 1000)));
  if (d.engine->status().state.load() == PlaybackState::armed) d.engine->request({RequestKind::disarm, nullptr});
  wait_feeding([&] { return d.job->idle() && d.schedule->idle(); }, std::chrono::seconds(10));
  log_line("rigdrived: stopped in state " + std::string(to_string(d.engine->status().state.load())));
  return 0;
}

std::string Daemon::status_line() const { return impl_->status_line(); }
void Daemon::hold_rt_loop_for_test(bool held) { impl_->driver->hold_for_test(held); }
std::size_t Daemon::control_clients() const { return impl_->server->clients(); }
const std::string& Daemon::socket_path() const { return impl_->opt.rig.socket_path; }
telemetry::MemoryPublisher* Daemon::memory_telemetry() { return impl_->memory; }

}  // namespace rigdrive::daemon
