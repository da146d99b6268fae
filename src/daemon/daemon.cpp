#include "rigdrive/daemon/daemon.hpp"

#include "rigdrive/can/in_process_bus.hpp"
#include "rigdrive/can/socketcan_bus.hpp"
#include "rigdrive/daemon/control_messages.hpp"
#include "rigdrive/daemon/control_protocol.hpp"
#include "rigdrive/daemon/control_server.hpp"
#include "rigdrive/daemon/drive_check.hpp"
#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/daemon/recorder.hpp"
#include "rigdrive/daemon/request_board.hpp"
#include "rigdrive/daemon/rt_driver.hpp"
#include "rigdrive/daemon/systemd_notify.hpp"
#include "rigdrive/daemon/telemetry_messages.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/rt/wakeup.hpp"
#include "rigdrive/sim/rig_nodes.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/telemetry/publisher.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>
#include <variant>

namespace rigdrive::daemon {

namespace {
void log_line(const std::string& s) { std::cerr << s << std::endl; }
// The shortest text that reads back as exactly `x`: a client takes the rig's rate from the status
// line and must not get 204.9 for 204.85.
std::string shortest(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}
}  // namespace

// Every channel a drive may carry (the actuators, and room for as many channels the rig ignores
// as it has responses, plus two) as 4-byte values for max_drive_s, padded by 4096 samples per
// channel (RPC III groups), plus 256 KiB of header. Computed in double: no overflow to wrap.
std::size_t max_drive_bytes(const RigConfig& rig) {
  const double samples = std::ceil(rig.max_drive_s * rig.sample_rate_hz) + 4096.0;
  const double channels = static_cast<double>(rig.actuators.size() + rig.responses.size()) + 2.0;
  const double bytes = 256.0 * 1024.0 + channels * samples * 4.0;
  return bytes >= static_cast<double>(max_blob_bytes) ? max_blob_bytes : static_cast<std::size_t>(bytes);
}

struct Daemon::Impl {
  DaemonOptions opt;
  std::chrono::milliseconds answer_timeout{1000};
  // Bus and rig.
  std::unique_ptr<can::InProcessBus> inproc;
  std::unique_ptr<can::Bus> host_bus;
  std::unique_ptr<can::Bus> node_bus;
  std::unique_ptr<sim::RigNodes> nodes;
  std::jthread nodes_thread;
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
  // The play job: one at a time.
  std::mutex job_mutex;
  std::condition_variable job_cv;
  std::unique_ptr<Recorder> job_recorder;  // guarded by job_mutex
  bool job_active = false;                 // guarded by job_mutex
  long long recordings = 0;                // guarded by job_mutex
  // Results still on their way to a client after the slot was freed: shutdown waits for them.
  std::atomic<int> results_in_flight{0};

  explicit Impl(DaemonOptions o) : opt(std::move(o)) {
    // Two ticks (one to take the request, one to publish) of the slowest tick the pacing allows,
    // with room for a loaded machine; never under a second unless the options say so.
    const double tick_s = opt.rig.pacing == Pacing::lockstep ? opt.rig.period_s() + opt.rig.lockstep_timeout_s : opt.rig.period_s();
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
        std::lock_guard<std::mutex> lock(job_mutex);
        if (job_recorder && job_recorder->add(r)) job_cv.notify_all();
      }
      RequestOutcome o;
      while (outcomes.pop(o)) board->deliver(o);
      FaultEvent f;
      while (faults.pop(f)) {
        log_line("rigdrived: " + describe(f));
        telemetry_faults.push(f);
      }
    }
  }

  void telemetry_main() {
    auto next_status = std::chrono::steady_clock::now();
    while (!threads_stop.load()) {
      const auto until_status =
          std::chrono::duration_cast<std::chrono::milliseconds>(next_status - std::chrono::steady_clock::now());
      telemetry_wakeup.wait_for(std::clamp(until_status, std::chrono::milliseconds(0), std::chrono::milliseconds(100)));
      TickRecord r;
      while (telemetry_records.pop(r)) {
        if (!publisher->publish(telemetry::sample_channel, encode_lcm(to_message(r)))) ++publish_failures;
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
        << " last_fault=" << to_string(e.last_fault.load()) << " overruns=" << t.overruns
        << " skipped=" << t.skipped_periods << " overflows=" << overflows()
        << " latency_p50_us=" << t.latency_p50_us << " latency_p99_us=" << t.latency_p99_us
        << " latency_max_us=" << t.latency_max_us << " fifo=" << (loop->setup().fifo ? 1 : 0)
        << " mlock=" << (loop->setup().memory_locked ? 1 : 0) << " interface=" << host_bus->name()
        << " rate_hz=" << shortest(opt.rig.sample_rate_hz) << " actuators=" << opt.rig.actuators.size()
        << " responses=" << opt.rig.responses.size();
    return out.str();
  }

  std::string no_answer(RequestKind kind) const {
    std::string why = "timeout no answer from the real-time loop in " + std::to_string(answer_timeout.count()) +
                      " ms (state " + state_name() + "); the " + std::string(to_string(kind)) +
                      " stays queued and is carried out if the loop resumes";
    if (kind == RequestKind::estop) why += " (use the rig's hardware emergency stop)";
    return why;
  }

  // The RT side's word on a request, or nullopt with the reply to send (queue full, timeout).
  std::optional<RequestOutcome> ask(RequestKind kind, const LoadedDrive* drive, std::string& failure) {
    const std::uint64_t id = board->submit(kind, drive);
    if (id == 0) {
      failure = "refused the real-time loop's request queue is full (state " + state_name() + ")";
      return std::nullopt;
    }
    std::optional<RequestOutcome> o = board->wait(id, answer_timeout);
    if (!o) {
      board->forget(id);
      failure = no_answer(kind);
    }
    return o;
  }

  std::string simple_request(RequestKind kind) {
    std::string failure;
    const std::optional<RequestOutcome> o = ask(kind, nullptr, failure);
    if (!o) return failure;
    const std::string verb(to_string(kind));
    if (o->done) return "ok " + verb + " state=" + std::string(to_string(o->after));
    return "refused " + verb + " is not allowed in state " + std::string(to_string(o->before));
  }

  // Waits until `pred` holds, `timeout` passes or the daemon's threads stop.
  template <typename Pred>
  bool wait_for(Pred pred, std::chrono::milliseconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    while (!pred()) {
      if (std::chrono::steady_clock::now() >= give_up || threads_stop.load()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

  void release_job() {
    std::lock_guard<std::mutex> lock(job_mutex);
    job_active = false;
    job_recorder.reset();
    job_cv.notify_all();
  }

  // Serves one `play <bytes>`; returns false when the connection must end (bytes not consumed).
  bool play(LineChannel& ch, std::size_t drive_bytes) {
    const std::size_t limit = max_drive_bytes(opt.rig);
    if (drive_bytes > limit) {
      ch.send_line("refused the drive is " + std::to_string(drive_bytes) + " bytes, more than this rig takes (" +
                   std::to_string(limit) + " bytes: playback.max_drive_s = " + shortest(opt.rig.max_drive_s) + " s at " +
                   shortest(opt.rig.sample_rate_hz) + " Hz)");
      return false;
    }
    const std::vector<std::uint8_t> blob = ch.read_blob(drive_bytes);
    signal::TimeHistory drive;
    try {
      drive = io::read_rpc3_from_memory(blob, "the drive sent over the control socket").history;
    } catch (const std::exception& e) {
      ch.send_line(std::string("refused cannot read the drive: ") + e.what());
      return true;
    }
    std::optional<DriveRefusal> refusal;
    try {
      refusal = check_drive(drive, opt.rig);
    } catch (const std::exception& e) {
      ch.send_line(std::string("refused ") + e.what());
      return true;
    }
    if (refusal) {
      ch.send_line("refused " + refusal->message());
      return true;
    }
    if (static_cast<double>(drive.samples()) > opt.rig.max_drive_s * opt.rig.sample_rate_hz + 0.5) {
      ch.send_line("refused the drive is " + shortest(static_cast<double>(drive.samples()) / opt.rig.sample_rate_hz) +
                   " s long, longer than playback.max_drive_s = " + shortest(opt.rig.max_drive_s) + " s");
      return true;
    }
    if (shutdown.load()) {
      ch.send_line("refused the daemon is shutting down");
      return true;
    }
    {
      std::lock_guard<std::mutex> lock(job_mutex);
      if (job_active) {
        ch.send_line("refused another drive is playing");
        return true;
      }
      RecordingFile file;
      if (!opt.rig.recording_dir.empty()) {
        file.path = next_recording_path();
        file.flush_interval_s = opt.rig.recording_flush_s;
      }
      try {
        job_recorder = std::make_unique<Recorder>(opt.rig, drive.samples(), file);
      } catch (const std::exception& e) {
        ch.send_line(std::string("refused cannot record: ") + e.what());
        return true;
      }
      job_active = true;
    }
    // The slot is freed on every way out; the drive outlives the engine's use of it (see below).
    struct JobEnd {
      Impl& d;
      ~JobEnd() { d.release_job(); }
    } job_end{*this};
    const LoadedDrive loaded = load_drive(drive, opt.rig);
    const EngineStatus& st = engine->status();
    const std::uint64_t arm_id = board->submit(RequestKind::arm, &loaded);
    if (arm_id == 0) {
      ch.send_line("refused the real-time loop's request queue is full (state " + state_name() + ")");
      return true;
    }
    std::optional<RequestOutcome> armed = board->wait(arm_id, answer_timeout);
    if (!armed) {
      // The loop may still take the arm when it resumes: queue a disarm right behind it, so both
      // are handled in the same tick and no command with ENABLE goes out for a play the client
      // was told is not played. The drive may go once the loop has handled the disarm.
      board->forget(arm_id);
      const std::uint64_t disarm_id = board->submit(RequestKind::disarm);
      ch.send_line(no_answer(RequestKind::arm) + "; the drive is not played (a disarm is queued behind it)");
      while (disarm_id != 0 && !threads_stop.load() && !board->wait(disarm_id, std::chrono::milliseconds(200))) {
      }
      board->forget(disarm_id);
      return false;
    }
    if (!armed->done) {
      // Not armed: a latched FAULT (needs reset), or another state. The engine never holds the
      // drive pointer unless armed, so returning is safe.
      const PlaybackState s = armed->before;
      ch.send_line(std::string("refused cannot arm in state ") + std::string(to_string(s)) +
                   (s == PlaybackState::fault ? " (run `rigdrive reset`)" : ""));
      return true;
    }
    bool client_gone = false;
    std::string failure;
    if (shutdown.load()) {
      // SIGTERM between arm and start: the shutdown disarms; do not start behind its back.
      ch.send_line("refused the daemon is shutting down");
      client_gone = true;
      board->forget(board->submit(RequestKind::disarm));
    }
    const std::optional<RequestOutcome> started =
        client_gone ? std::nullopt : ask(RequestKind::start, nullptr, failure);
    if (!client_gone && (!started || !started->done)) {
      // No word or refused (a fault in between): make sure it does not start later, then let
      // the recording end as the loop goes back to rest.
      ch.send_line(started ? "refused cannot start in state " + std::string(to_string(started->before)) : failure);
      client_gone = true;
      board->forget(board->submit(RequestKind::stop));
    }
    // Progress while the recorder fills; the drive stays alive until the engine is back at rest
    // (the recorder finishes on the first tick back in IDLE or FAULT).
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(job_mutex);
        if (job_cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return job_recorder->finished(); })) break;
      }
      if (threads_stop.load()) return false;
      if (!client_gone) {
        try {
          ch.send_line("progress " + std::to_string(st.drive_index.load()) + " " + std::to_string(loaded.samples) + " " +
                       state_name());
        } catch (const std::exception& e) {
          client_gone = true;  // keep playing: the rig ramps out on its own schedule, not the client's
          log_line(std::string("rigdrived: the playing client is gone (") + e.what() + "); the play goes on and is recorded");
        }
      }
    }
    wait_for([&] { return !rules(st.state.load()).nodes_enabled; }, std::chrono::milliseconds(5000));
    Recording rec;
    {
      std::lock_guard<std::mutex> lock(job_mutex);
      rec = job_recorder->result();
    }
    // The play has ended: the next one may start while this result travels to a slow client.
    if (client_gone) return false;
    ++results_in_flight;
    struct InFlight {
      std::atomic<int>& n;
      ~InFlight() { --n; }
    } in_flight{results_in_flight};
    release_job();
    const char* outcome = rec.ended_in_fault ? "fault" : (rec.drive_completed ? "ok" : "stopped");
    std::ostringstream done;
    done << "done " << outcome << " lost=" << rec.lost_ticks << " samples=" << rec.window.samples()
         << " missing=" << rec.missing_drive_samples << " last_fault=" << to_string(st.last_fault.load());
    // Where the full record is (or why it is not): the client shows the line as it is.
    if (!rec.file.empty()) done << " recording=" << rec.file;
    if (!rec.file_error.empty()) {
      std::string why = rec.file_error;
      for (char& c : why) {
        if (c == '\n') c = ' ';
      }
      done << " recording_error=" << why;
    }
    ch.send_line(done.str());
    // The client gets the play window (sample i belongs to drive sample i), or, for a playback
    // that never reached PLAYING and was kept in memory, the ramps.
    io::Rpc3WriteOptions o;
    o.floating_point = true;
    o.time_type = io::Rpc3TimeType::Response;
    o.operation = "rigdrived";
    o.extra = recording_records(rec);
    o.extra.erase("RIGDRIVE_FIRST_PLAY_SAMPLE");
    const signal::TimeHistory& h = rec.window.samples() > 0 ? rec.window : rec.full;
    const std::vector<std::uint8_t> bytes = h.samples() > 0 ? io::encode_rpc3(h, o) : std::vector<std::uint8_t>{};
    ch.send_line("file " + std::to_string(bytes.size()));
    ch.send_blob(bytes);
    return true;
  }

  // <recording_dir>/play-<UTC time>-<n>.rsp: sortable by time, unique within a daemon's life
  // (two playbacks in one second differ by n) and across restarts (the time moves on).
  std::string next_recording_path() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
    return (std::filesystem::path(opt.rig.recording_dir) /
            ("play-" + std::string(stamp) + "-" + std::to_string(++recordings) + ".rsp"))
        .string();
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
  void serve(LineChannel& ch) {
    while (auto line = ch.read_line()) {
      const auto parsed = parse_request(*line);
      if (const auto* refusal = std::get_if<std::string>(&parsed)) {
        ch.send_line(*refusal);
        // A bad play line leaves its bytes unread: nothing after it can be read as lines.
        if (line->rfind("play", 0) == 0) return;
        continue;
      }
      const ControlRequest& r = std::get<ControlRequest>(parsed);
      switch (r.verb) {
        case Verb::status: ch.send_line(status_line()); break;
        case Verb::play:
          if (!play(ch, r.drive_bytes)) return;
          break;
        case Verb::stop: ch.send_line(simple_request(RequestKind::stop)); break;
        case Verb::estop: ch.send_line(simple_request(RequestKind::estop)); break;
        case Verb::reset: ch.send_line(simple_request(RequestKind::reset)); break;
        case Verb::disarm: ch.send_line(simple_request(RequestKind::disarm)); break;
      }
    }
  }
};

Daemon::Daemon(DaemonOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  validate(impl_->opt.rig);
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
  if (d.server) d.server->stop();
  d.recorder_wakeup.signal();
  d.telemetry_wakeup.signal();
  if (d.recorder_thread.joinable()) d.recorder_thread.join();
  if (d.telemetry_thread.joinable()) d.telemetry_thread.join();
  if (d.nodes_thread.joinable()) {
    d.nodes_thread.request_stop();
    d.nodes_thread.join();
  }
}

void Daemon::start() {
  Impl& d = *impl_;
  const RigConfig& rig = d.opt.rig;
  // The socket first: a second daemon on a live socket must not touch the rig at all.
  ControlServerOptions so;
  so.socket_path = rig.socket_path;
  so.group = rig.socket_group;
  so.group_check = d.opt.socket_group_check;
  so.max_clients = d.opt.max_clients;
  so.send_stall_limit = d.opt.send_stall_limit;
  d.server = std::make_unique<ControlServer>(so, [&d](LineChannel& ch) { d.serve(ch); }, log_line);
  d.server->bind();
  can::SessionConfig session = session_config(rig);
  if (d.opt.embedded_sim) {
    d.inproc = std::make_unique<can::InProcessBus>("inproc-sim");
    d.host_bus = d.inproc->open(can::host_filters());
    d.node_bus = d.inproc->open(sim::RigNodes::filters());
    sim::TrailerParams params;
    params.sample_rate_hz = rig.sample_rate_hz;
    auto plant = std::make_unique<sim::TrailerAxle>(params);
    if (static_cast<int>(rig.actuators.size()) != plant->actuators() ||
        static_cast<int>(rig.responses.size()) != plant->responses()) {
      throw std::runtime_error("--sim plays the trailer axle: the configuration must have 2 actuators and 2 responses");
    }
    // The simulator is a thread of this process at normal priority: on a loaded machine it
    // answers late, and in realtime pacing late is lost. Its answers are the rig's, so wait for
    // them (lockstep window): a late tick is then an overrun, never a lost sample or a fault.
    // Its heartbeats come late the same way, and a host waiting in lockstep sends none for up to
    // lockstep_timeout_s: both heartbeat watches get that much more time plus a second.
    const auto slack = std::chrono::nanoseconds(static_cast<std::int64_t>((rig.lockstep_timeout_s + 1.0) * 1e9));
    sim::NodeConfig nc;
    nc.scale_m = rig.actuators[0].scale_m;
    nc.host_heartbeat_timeout += slack;
    d.nodes = std::make_unique<sim::RigNodes>(std::move(plant), *d.node_bus, nc);
    d.nodes_thread = std::jthread([&d](std::stop_token s) { d.nodes->run(s); });
    RigConfig waiting = rig;
    waiting.pacing = Pacing::lockstep;
    session = session_config(waiting);
    session.node_heartbeat_timeout += slack;
    if (rig.pacing == Pacing::realtime) {
      log_line("rigdrived: --sim waits up to lockstep_timeout_s for the simulator's answers (lockstep), whatever "
               "playback.pacing says");
    }
  } else {
    can::SocketCanOptions co;
    co.interface = rig.can_interface;
    co.filters = can::host_filters();
    d.host_bus = std::make_unique<can::SocketCanBus>(co);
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
  wait_feeding([&] {
    std::lock_guard<std::mutex> lock(d.job_mutex);
    return !d.job_active && d.results_in_flight.load() == 0;
  }, std::chrono::seconds(10));
  log_line("rigdrived: stopped in state " + std::string(to_string(d.engine->status().state.load())));
  return 0;
}

std::string Daemon::status_line() const { return impl_->status_line(); }
void Daemon::hold_rt_loop_for_test(bool held) { impl_->driver->hold_for_test(held); }
std::size_t Daemon::control_clients() const { return impl_->server->clients(); }
const std::string& Daemon::socket_path() const { return impl_->opt.rig.socket_path; }
telemetry::MemoryPublisher* Daemon::memory_telemetry() { return impl_->memory; }

}  // namespace rigdrive::daemon
