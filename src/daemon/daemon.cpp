#include "rigdrive/daemon/daemon.hpp"

#include "rigdrive/can/in_process_bus.hpp"
#include "rigdrive/can/socketcan_bus.hpp"
#include "rigdrive/daemon/control_protocol.hpp"
#include "rigdrive/daemon/drive_check.hpp"
#include "rigdrive/daemon/limits_reply.hpp"
#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/daemon/recorder.hpp"
#include "rigdrive/daemon/rt_driver.hpp"
#include "rigdrive/daemon/systemd_notify.hpp"
#include "rigdrive/daemon/telemetry_messages.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/sim/rig_nodes.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/telemetry/publisher.hpp"

#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <list>
#include <mutex>
#include <sstream>
#include <thread>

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

struct Daemon::Impl {
  DaemonOptions opt;
  // Bus and rig.
  std::unique_ptr<can::InProcessBus> inproc;
  std::unique_ptr<can::Bus> host_bus;
  std::unique_ptr<can::Bus> node_bus;
  std::unique_ptr<sim::RigNodes> nodes;
  std::jthread nodes_thread;
  std::unique_ptr<can::PlaybackSession> session;
  // RT side.
  rt::Handoff<TickRecord> records{16384};
  rt::Handoff<TickRecord> telemetry_records{16384};
  rt::Handoff<FaultEvent> faults{256};
  rt::Handoff<FaultEvent> telemetry_faults{256};
  std::unique_ptr<PlaybackEngine> engine;
  std::unique_ptr<RtDriver> driver;
  std::unique_ptr<rt::PeriodicLoop> loop;
  // Telemetry.
  std::unique_ptr<telemetry::Publisher> publisher;
  telemetry::MemoryPublisher* memory = nullptr;
  std::atomic<std::uint64_t> publish_failures{0};
  // Threads.
  std::atomic<bool> shutdown{false};
  std::atomic<bool> threads_stop{false};
  std::thread recorder_thread, telemetry_thread, accept_thread;
  std::mutex connections_mutex;
  std::list<std::thread> connections;
  int listen_fd = -1;
  gid_t group_id = 0;
  // The play job: one at a time.
  std::mutex job_mutex;
  std::condition_variable job_cv;
  std::unique_ptr<Recorder> job_recorder;  // guarded by job_mutex
  bool job_active = false;
  long long recordings = 0;  // guarded by job_mutex

  explicit Impl(DaemonOptions o) : opt(std::move(o)) {}

  std::uint64_t overflows() const {
    return records.overflows() + telemetry_records.overflows() + faults.overflows() + telemetry_faults.overflows();
  }

  void recorder_main() {
    while (!threads_stop.load()) {
      bool any = false;
      TickRecord r;
      while (records.pop(r)) {
        any = true;
        std::lock_guard<std::mutex> lock(job_mutex);
        if (job_recorder && job_recorder->add(r)) job_cv.notify_all();
      }
      FaultEvent f;
      while (faults.pop(f)) {
        any = true;
        log_line("rigdrived: " + describe(f));
        telemetry_faults.push(f);
      }
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  void telemetry_main() {
    auto next_status = std::chrono::steady_clock::now();
    while (!threads_stop.load()) {
      bool any = false;
      TickRecord r;
      while (telemetry_records.pop(r)) {
        any = true;
        if (!publisher->publish(telemetry::sample_channel, encode_lcm(to_message(r)))) ++publish_failures;
      }
      FaultEvent f;
      while (telemetry_faults.pop(f)) {
        any = true;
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
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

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

  // Waits until `pred` holds or `timeout`; polls the RT side's atomics.
  template <typename Pred>
  bool wait_for(Pred pred, std::chrono::milliseconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    while (!pred()) {
      if (std::chrono::steady_clock::now() >= give_up) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

  bool simple_request(RequestKind kind) {
    const std::uint64_t refused = engine->status().refused_requests.load();
    const std::uint64_t ticks = engine->status().ticks.load();
    if (!engine->request({kind, nullptr})) return false;
    wait_for([&] { return engine->status().ticks.load() >= ticks + 2; }, std::chrono::milliseconds(2000));
    return engine->status().refused_requests.load() == refused;
  }

  void play(LineChannel& ch, std::size_t drive_bytes) {
    const std::vector<std::uint8_t> blob = ch.read_blob(drive_bytes);
    signal::TimeHistory drive;
    try {
      drive = io::read_rpc3_from_memory(blob, "the drive sent over the control socket").history;
    } catch (const std::exception& e) {
      ch.send_line(std::string("refused cannot read the drive: ") + e.what());
      return;
    }
    std::optional<DriveRefusal> refusal;
    try {
      refusal = check_drive(drive, opt.rig);
    } catch (const std::exception& e) {
      ch.send_line(std::string("refused ") + e.what());
      return;
    }
    if (refusal) {
      ch.send_line("refused " + refusal->message());
      return;
    }
    if (shutdown.load()) {
      ch.send_line("refused the daemon is shutting down");
      return;
    }
    {
      std::lock_guard<std::mutex> lock(job_mutex);
      if (job_active) {
        ch.send_line("refused another drive is playing");
        return;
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
        return;
      }
      job_active = true;
    }
    struct JobEnd {
      Impl& d;
      ~JobEnd() {
        std::lock_guard<std::mutex> lock(d.job_mutex);
        d.job_active = false;
        d.job_recorder.reset();
        d.job_cv.notify_all();
      }
    } job_end{*this};
    const LoadedDrive loaded = load_drive(drive, opt.rig);
    const EngineStatus& st = engine->status();
    // Two ticks after the request the RT loop has handled it, whatever it decided.
    const std::uint64_t ticks_before = st.ticks.load();
    const bool queued = engine->request({RequestKind::arm, &loaded});
    wait_for([&] { return st.ticks.load() >= ticks_before + 2; }, std::chrono::milliseconds(2000));
    if (!queued || st.state.load() != PlaybackState::armed) {
      // Not armed: a latched FAULT (needs reset) or the RT loop is not ticking. The engine never
      // holds the drive pointer unless armed, so returning is safe.
      ch.send_line(std::string("refused cannot arm in state ") + std::string(to_string(st.state.load())) +
                   (st.state.load() == PlaybackState::fault ? " (run `rigdrive reset`)" : ""));
      return;
    }
    engine->request({RequestKind::start, nullptr});
    // Progress while the recorder fills; the drive stays alive until the engine is back at rest.
    bool client_gone = false;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(job_mutex);
        if (job_cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return job_recorder->finished(); })) break;
      }
      if (!client_gone) {
        try {
          ch.send_line("progress " + std::to_string(st.drive_index.load()) + " " + std::to_string(loaded.samples) + " " +
                       std::string(to_string(st.state.load())));
        } catch (const std::exception&) {
          client_gone = true;  // keep playing: the rig ramps out on its own schedule, not the client's
        }
      }
    }
    wait_for([&] { return !rules(st.state.load()).nodes_enabled; }, std::chrono::milliseconds(5000));
    Recording rec;
    {
      std::lock_guard<std::mutex> lock(job_mutex);
      rec = job_recorder->result();
    }
    if (client_gone) return;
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

  void serve(int fd) {
    LineChannel ch(fd);
    try {
      const PeerCredentials peer = peer_credentials(fd);
      if (opt.socket_group_check && !peer_allowed(peer, group_id, ::geteuid())) {
        ch.send_line("refused uid " + std::to_string(peer.uid) + " is not in the group '" + opt.rig.socket_group +
                     "' (add the user to it: usermod -aG " + opt.rig.socket_group + " USER)");
        log_line("rigdrived: refused a control connection from uid " + std::to_string(peer.uid) + " pid " +
                 std::to_string(peer.pid));
        return;
      }
      while (auto line = ch.read_line()) {
        std::istringstream in(*line);
        std::string cmd;
        in >> cmd;
        if (cmd == "status") {
          ch.send_line(status_line());
        } else if (cmd == "limits") {
          ch.send_line(limits_reply(opt.rig));
        } else if (cmd == "stop" || cmd == "estop" || cmd == "reset" || cmd == "disarm") {
          const RequestKind kind = cmd == "stop" ? RequestKind::stop
                                   : cmd == "estop" ? RequestKind::estop
                                   : cmd == "reset" ? RequestKind::reset
                                                    : RequestKind::disarm;
          const bool ok = simple_request(kind);
          ch.send_line(ok ? "ok " + cmd + " state=" + std::string(to_string(engine->status().state.load()))
                          : "refused " + cmd + " is not allowed in state " + std::string(to_string(engine->status().state.load())));
        } else if (cmd == "play") {
          std::size_t n = 0;
          if (!(in >> n) || n == 0) {
            ch.send_line("refused usage: play <bytes>, then the RPC III drive");
            continue;
          }
          play(ch, n);
        } else {
          ch.send_line("refused unknown command '" + cmd + "' (status, limits, play, stop, estop, reset, disarm)");
        }
      }
    } catch (const std::exception& e) {
      log_line(std::string("rigdrived: control connection: ") + e.what());
    }
  }

  void bind_socket() {
    const std::string& path = opt.rig.socket_path;
    if (path.size() >= sizeof(sockaddr_un{}.sun_path)) throw std::runtime_error("control socket path too long: " + path);
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
    ::unlink(path.c_str());
    listen_fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (listen_fd < 0) throw std::runtime_error(std::string("control socket: ") + std::strerror(errno));
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    const mode_t old = ::umask(0117);  // 0660: owner and group only
    const int rc = ::bind(listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    ::umask(old);
    if (rc != 0) throw std::runtime_error("control socket: cannot bind " + path + ": " + std::strerror(errno));
    if (opt.socket_group_check) {
      if (const struct group* g = ::getgrnam(opt.rig.socket_group.c_str())) {
        group_id = g->gr_gid;
        if (::chown(path.c_str(), static_cast<uid_t>(-1), group_id) != 0) {
          log_line("rigdrived: cannot give " + path + " to group " + opt.rig.socket_group + ": " + std::strerror(errno));
        }
      } else {
        throw std::runtime_error("control socket: group '" + opt.rig.socket_group +
                                 "' does not exist (the package creates it with sysusers; or set control.group)");
      }
    } else {
      ::chmod(path.c_str(), 0666);
    }
    if (::listen(listen_fd, 8) != 0) throw std::runtime_error(std::string("control socket: listen: ") + std::strerror(errno));
  }

  void accept_main() {
    while (!threads_stop.load()) {
      const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) {
        if (errno == EINTR) continue;
        if (threads_stop.load()) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      std::lock_guard<std::mutex> lock(connections_mutex);
      connections.emplace_back([this, fd] { serve(fd); });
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
  if (d.listen_fd >= 0) {
    ::shutdown(d.listen_fd, SHUT_RDWR);
    ::close(d.listen_fd);
    ::unlink(d.opt.rig.socket_path.c_str());
  }
  if (d.accept_thread.joinable()) d.accept_thread.join();
  {
    std::lock_guard<std::mutex> lock(d.connections_mutex);
    for (auto& t : d.connections) t.detach();  // blocked readers end with the process
  }
  if (d.loop) {
    d.loop->request_stop();
    d.loop->join();
  }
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
    sim::NodeConfig nc;
    nc.scale_m = rig.actuators[0].scale_m;
    d.nodes = std::make_unique<sim::RigNodes>(std::move(plant), *d.node_bus, nc);
    d.nodes_thread = std::jthread([&d](std::stop_token s) { d.nodes->run(s); });
  } else {
    can::SocketCanOptions so;
    so.interface = rig.can_interface;
    so.filters = can::host_filters();
    d.host_bus = std::make_unique<can::SocketCanBus>(so);
  }
  d.prepare_recording_dir();
  d.session = std::make_unique<can::PlaybackSession>(*d.host_bus, session_config(rig));
  if (d.opt.use_lcm) {
    d.publisher = std::make_unique<telemetry::LcmPublisher>(rig.lcm_url);
  } else {
    auto mem = std::make_unique<telemetry::MemoryPublisher>();
    d.memory = mem.get();
    d.publisher = std::move(mem);
  }
  d.engine = std::make_unique<PlaybackEngine>(rig, *d.session, &d.records, &d.telemetry_records, &d.faults);
  d.driver = std::make_unique<RtDriver>(*d.engine);
  d.loop = std::make_unique<rt::PeriodicLoop>(loop_options(rig, d.opt.lock_memory), *d.driver);
  d.recorder_thread = std::thread([&d] { d.recorder_main(); });
  d.telemetry_thread = std::thread([&d] { d.telemetry_main(); });
  d.loop->start();
  for (const std::string& m : d.loop->setup().messages) log_line("rigdrived: " + m);  // said once
  d.bind_socket();
  d.accept_thread = std::thread([&d] { d.accept_main(); });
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
    return !d.job_active;
  }, std::chrono::seconds(10));
  log_line("rigdrived: stopped in state " + std::string(to_string(d.engine->status().state.load())));
  return 0;
}

std::string Daemon::status_line() const { return impl_->status_line(); }
const std::string& Daemon::socket_path() const { return impl_->opt.rig.socket_path; }
telemetry::MemoryPublisher* Daemon::memory_telemetry() { return impl_->memory; }

}  // namespace rigdrive::daemon
