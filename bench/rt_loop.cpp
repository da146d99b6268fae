// The RT loop beside cyclictest (Debian rt-tests), in the same run, at the same period and
// SCHED_FIFO priority, without and with load on the other core. Prints the wake-up latency
// distributions of both (p50, p99, p99.9, max) and the loop's overruns. The loop runs the
// daemon's real tick: the playback engine against the simulated trailer on the in-process bus.
//
//   bench_rt_loop                 30 s per phase (default)
//   bench_rt_loop --seconds 600 --phases quiet   the 10-minute zero-overrun run, once
//   options: --rate 204.8 --priority 80 --cpu 0 --load-cpu 1 --phases both|quiet|loaded
//
// Goal (issue 6): the loop's p99.9 within 1.5 x cyclictest's; zero overruns at 204.8 Hz.
// Needs root (or CAP_SYS_NICE) for SCHED_FIFO; says so and runs anyway otherwise.

#include "rigdrive/can/in_process_bus.hpp"
#include "rigdrive/daemon/playback_engine.hpp"
#include "rigdrive/daemon/rt_driver.hpp"
#include "rigdrive/sim/rig_nodes.hpp"
#include "rigdrive/sim/trailer.hpp"

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <thread>
#include <vector>

using namespace rigdrive;

namespace {

struct Distribution {
  double p50 = 0, p99 = 0, p999 = 0, max = 0;
  unsigned long long count = 0;
};

Distribution from_histogram(const std::map<long, unsigned long long>& bins, double max_us) {
  Distribution d;
  for (const auto& [us, n] : bins) d.count += n;
  d.max = max_us;
  unsigned long long seen = 0;
  const double want[3] = {0.5, 0.99, 0.999};
  double* out[3] = {&d.p50, &d.p99, &d.p999};
  int k = 0;
  for (const auto& [us, n] : bins) {
    seen += n;
    while (k < 3 && static_cast<double>(seen) >= want[k] * static_cast<double>(d.count)) *out[k++] = static_cast<double>(us + 1);
  }
  return d;
}

// Runs cyclictest for `seconds` and parses its histogram (-h) output.
Distribution run_cyclictest(double period_us, int priority, int cpu, int seconds, std::string& error) {
  const std::string cmd = "cyclictest -m -q -t1 -p" + std::to_string(priority) + " -i" +
                          std::to_string(static_cast<long>(std::lround(period_us))) + " -a" + std::to_string(cpu) +
                          " -D" + std::to_string(seconds) + " -h20000 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) {
    error = "cannot start cyclictest (apt-get install rt-tests)";
    return {};
  }
  std::map<long, unsigned long long> bins;
  double max_us = 0;
  char line[512];
  std::string all;
  while (fgets(line, sizeof line, p) != nullptr) {
    all += line;
    long us = 0;
    unsigned long long n = 0;
    if (std::sscanf(line, "%ld %llu", &us, &n) == 2 && line[0] != '#') {
      if (n > 0) bins[us] += n;
    } else if (std::string(line).rfind("# Max Latencies:", 0) == 0) {
      std::sscanf(line + 16, "%lf", &max_us);
    }
  }
  const int rc = pclose(p);
  if (rc != 0 || bins.empty()) error = "cyclictest failed: " + all.substr(0, 400);
  return from_histogram(bins, max_us);
}

struct LoopResult {
  Distribution latency;
  unsigned long long overruns = 0;
  unsigned long long lost_ticks = 0;
  bool fifo = false;
};

LoopResult run_loop(double rate, int priority, int cpu, int seconds) {
  rig::RigConfig rig;
  rig.sample_rate_hz = rate;
  rig.pacing = rig::Pacing::realtime;
  rig.rt_priority = priority;
  rig.rt_cpu = cpu;
  for (int i = 0; i < 2; ++i) {
    rig::ActuatorConfig a;
    a.name = i == 0 ? "LEFT_Z" : "RIGHT_Z";
    a.node = static_cast<std::uint8_t>(i + 1);
    rig.actuators.push_back(a);
  }
  rig.responses = {{"LEFT_AZ", "m/s^2", 1}, {"RIGHT_AZ", "m/s^2", 2}};
  can::InProcessBus bus("bench");
  auto host = bus.open(can::host_filters());
  auto node_bus = bus.open(sim::RigNodes::filters());
  sim::TrailerParams tp;
  tp.sample_rate_hz = rate;
  sim::RigNodes nodes(std::make_unique<sim::TrailerAxle>(tp), *node_bus, sim::NodeConfig{});
  std::jthread node_thread([&](std::stop_token s) { nodes.run(s); });
  sched_param sp{};
  sp.sched_priority = priority - 1;
  pthread_setschedparam(node_thread.native_handle(), SCHED_FIFO, &sp);
  can::PlaybackSession session(*host, daemon::session_config(rig));
  rt::Handoff<daemon::TickRecord> records(1 << 16);
  daemon::PlaybackEngine engine(rig, session, &records, nullptr, nullptr);
  // A drive as long as the run: a gentle 1 Hz sine, so the engine plays (not idles) throughout.
  const auto samples = static_cast<long long>(seconds * rate) + 10;
  daemon::LoadedDrive drive;
  drive.actuators = 2;
  drive.samples = samples;
  drive.setpoints_m.resize(static_cast<std::size_t>(2 * samples));
  for (long long k = 0; k < samples; ++k) {
    const double x = 0.005 * std::sin(2 * 3.141592653589793 * static_cast<double>(k) / rate);
    drive.setpoints_m[static_cast<std::size_t>(2 * k)] = x;
    drive.setpoints_m[static_cast<std::size_t>(2 * k + 1)] = -x;
  }
  daemon::RtDriver driver(engine);
  rt::PeriodicLoop loop(daemon::loop_options(rig, true), driver);
  loop.start();
  LoopResult out;
  out.fifo = loop.setup().fifo;
  for (const auto& m : loop.setup().messages) std::printf("  note: %s\n", m.c_str());
  engine.request({daemon::RequestKind::arm, &drive});
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  engine.request({daemon::RequestKind::start, nullptr});
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  daemon::TickRecord r;
  while (std::chrono::steady_clock::now() < end) {
    while (records.pop(r)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  loop.request_stop();
  loop.join();
  const rt::TimingSummary s = loop.stats().summary();
  out.latency = {s.latency_p50_us, s.latency_p99_us, s.latency_p999_us, s.latency_max_us, s.ticks};
  out.overruns = s.overruns;
  out.lost_ticks = engine.status().lost_ticks.load();
  return out;
}

void print_row(const char* name, const Distribution& d) {
  std::printf("  %-22s p50 %7.0f us  p99 %7.0f us  p99.9 %7.0f us  max %7.0f us  (%llu samples)\n", name, d.p50, d.p99,
              d.p999, d.max, d.count);
}

}  // namespace

int main(int argc, char** argv) {
  int seconds = 30;
  double rate = 204.8;
  int priority = 80;
  int cpu = 0;
  int load_cpu = 1;
  std::string phases = "both";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--seconds") seconds = std::atoi(v);
    else if (k == "--rate") rate = std::atof(v);
    else if (k == "--priority") priority = std::atoi(v);
    else if (k == "--cpu") cpu = std::atoi(v);
    else if (k == "--load-cpu") load_cpu = std::atoi(v);
    else if (k == "--phases") phases = v;
    else {
      std::fprintf(stderr, "unknown option %s (--seconds --rate --priority --cpu --load-cpu --phases)\n", k.c_str());
      return 2;
    }
  }
  if (phases != "both" && phases != "quiet" && phases != "loaded") {
    std::fprintf(stderr, "--phases %s: expected both, quiet (no load) or loaded (load on the other core)\n", phases.c_str());
    return 2;
  }
  if (seconds < 1) {
    std::fprintf(stderr, "--seconds must be at least 1\n");
    return 2;
  }
  const double period_us = 1e6 / rate;
  std::printf("RT loop vs cyclictest: %.1f Hz (period %.1f us), SCHED_FIFO %d, CPU %d, %d s per phase\n", rate,
              period_us, priority, cpu, seconds);
  for (int phase = phases == "loaded" ? 1 : 0; phase < (phases == "quiet" ? 1 : 2); ++phase) {
    std::atomic<bool> stop{false};
    std::vector<std::thread> load;
    if (phase == 1) {
      // Load on the other core: a busy loop touching memory, at normal priority.
      load.emplace_back([&] {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(static_cast<unsigned>(load_cpu), &set);
        pthread_setaffinity_np(pthread_self(), sizeof set, &set);
        std::vector<double> buf(1 << 22, 1.0);
        double acc = 0;
        while (!stop.load(std::memory_order_relaxed)) {
          for (std::size_t i = 0; i < buf.size(); i += 16) acc += buf[i] * 1.0000001;
        }
        std::printf("%s", acc == 42.0 ? " " : "");
      });
    }
    std::printf("%s load on CPU %d:\n", phase == 0 ? "without" : "with", load_cpu);
    std::string error;
    Distribution cyclic;
    std::thread ct([&] { cyclic = run_cyclictest(period_us, priority, cpu, seconds, error); });
    const LoopResult loop = run_loop(rate, priority, cpu, seconds);
    ct.join();
    stop = true;
    for (auto& t : load) t.join();
    print_row("cyclictest", cyclic);
    if (!error.empty()) std::printf("  (%s)\n", error.c_str());
    print_row(loop.fifo ? "rigdrive RT loop" : "rigdrive RT loop (no FIFO)", loop.latency);
    std::printf("  loop overruns %llu, lost ticks %llu; p99.9 ratio loop/cyclictest %.2f (goal <= 1.5)\n", loop.overruns,
                loop.lost_ticks, cyclic.p999 > 0 ? loop.latency.p999 / cyclic.p999 : 0.0);
  }
  return 0;
}
