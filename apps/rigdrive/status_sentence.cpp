#include "status_sentence.hpp"

#include "fault_words.hpp"

#include "rigdrive/link/control_protocol.hpp"

#include <cstdio>
#include <cstdlib>

namespace rigdrive::cli {

namespace {

std::string plural(const std::string& n, const char* one, const char* many) {
  return n + " " + (n == "1" ? one : many);
}

std::string state_words(const Fields& f, double rate_hz) {
  const std::string state = field(f, "state");
  const std::string samples = field(f, "drive_samples");
  if (state == "IDLE") return "idle (no drive loaded)";
  if (state == "ARMED") return "armed: a drive of " + samples + " samples is loaded and the actuators hold";
  if (state == "RAMP_IN") return "ramping in to the drive's first sample";
  if (state == "RAMP_OUT") return "ramping out to the hold position";
  if (state == "FAULT") return "in FAULT, latched until `rigdrive reset`; the actuators are disabled";
  if (state == "PLAYING") {
    const long long i = std::atoll(field(f, "drive_index").c_str());
    const long long n = std::atoll(samples.c_str());
    char at[128];
    if (rate_hz > 0) {
      std::snprintf(at, sizeof at, "playing drive sample %lld of %lld (%.1f s of %.1f s)", i, n,
                    static_cast<double>(i) / rate_hz, static_cast<double>(n) / rate_hz);
    } else {
      std::snprintf(at, sizeof at, "playing drive sample %lld of %lld", i, n);
    }
    return at;
  }
  return "in state " + state;
}

// A schedule's progress, from the schedule_* fields (ScheduleJob::status_fields); empty with none.
std::string schedule_words(const Fields& f) {
  const std::string state = field(f, "schedule");
  if (state.empty() || state == "none") return "";
  const std::string plays = field(f, "schedule_plays");
  if (!field(f, "schedule_next_play").empty()) {
    if (state == "done") return " The last schedule (" + plural(plays, "play", "plays") + ") ran to its end.";
    return " A schedule was interrupted before play " + field(f, "schedule_next_play") + " of " + plays +
           ": `rigdrive schedule resume` goes on from there.";
  }
  std::string s = " Schedule: " + field(f, "schedule_plays_done") + " of " + plural(plays, "play", "plays") + " done";
  if (!field(f, "schedule_play").empty()) {
    s += ", playing entry " + field(f, "schedule_entry") + " (cycle " + field(f, "schedule_cycle") + ", repeat " +
         field(f, "schedule_repeat") + ")";
  }
  char t[96];
  std::snprintf(t, sizeof t, ", %.0f s played, %.0f s to go", std::atof(field(f, "schedule_elapsed_s").c_str()),
                std::atof(field(f, "schedule_remaining_s").c_str()));
  s += t;
  s += "; the response drifted at most " + field(f, "schedule_drift_max") + " from its first play";
  const std::string end = field(f, "schedule_end");
  if (!end.empty()) s += "; it ended: " + end;
  return s + ".";
}

}  // namespace

std::string status_sentence(const std::string& status) {
  if (status.rfind("status ", 0) != 0) return status;
  const Fields f = link::parse_fields(status);
  const double rate_hz = std::atof(field(f, "rate_hz").c_str());
  std::string s = "rigdrived on " + field(f, "interface") + " (" + field(f, "rate_hz") + " Hz, " +
                  plural(field(f, "actuators"), "actuator", "actuators") + ", " +
                  plural(field(f, "responses"), "response channel", "response channels") + ") is " +
                  state_words(f, rate_hz) + ".";
  s += " Since it started: " + plural(field(f, "ticks"), "tick", "ticks") + ", " + field(f, "lost_ticks") +
       " with an answer lost, " + plural(field(f, "faults"), "fault", "faults");
  const std::string warnings = field(f, "response_warnings");
  if (!warnings.empty()) s += ", " + plural(warnings, "response warning", "response warnings");
  s += ".";
  const std::string cause = field(f, "last_fault");
  if (!cause.empty() && cause != "none") s += " The last fault, not yet reset: " + fault_words(f, rate_hz) + ".";
  s += schedule_words(f);
  const bool fifo = field(f, "fifo") == "1";
  const bool mlock = field(f, "mlock") == "1";
  s += std::string(" The real-time loop runs ") + (fifo ? "SCHED_FIFO" : "without SCHED_FIFO (its timing is not guaranteed)") +
       (mlock ? " with its memory locked" : ", memory not locked") + "; wake-up latency " + field(f, "latency_p50_us") +
       " us median, " + field(f, "latency_p99_us") + " us at the 99th percentile, " + field(f, "latency_max_us") +
       " us at most; " + plural(field(f, "overruns"), "overrun", "overruns") + ", " +
       plural(field(f, "skipped"), "period skipped", "periods skipped") + ", " +
       plural(field(f, "overflows"), "record dropped", "records dropped") + ".";
  return s;
}

}  // namespace rigdrive::cli
