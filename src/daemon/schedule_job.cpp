#include "rigdrive/daemon/schedule_job.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/rpc3_stream.hpp"
#include "rigdrive/rt/clock.hpp"
#include "rigdrive/schedule/plan_stream.hpp"
#include "rigdrive/schedule/play_summary.hpp"
#include "rigdrive/schedule/progress_file.hpp"
#include "rigdrive/schedule/response_file.hpp"
#include "rigdrive/schedule/schedule_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <deque>
#include <filesystem>
#include <map>
#include <set>
#include <span>
#include <sstream>

namespace rigdrive::daemon {

namespace {

// Where the feeder starts a play in the stream: its first row and that row's sample (negative
// for the rows of a join into it).
struct Segment {
  long long first_row = 0;
  long long play = 0;
  long long first_sample = 0;
};

std::string reference_path(const std::string& dir, int block) {
  return (std::filesystem::path(dir) / ("reference-" + std::to_string(block) + ".f32")).string();
}

std::string record_path(const std::string& dir, long long play) {
  return (std::filesystem::path(dir) / ("play-" + std::to_string(play) + ".rsp")).string();
}

// The finished full records of `dir` by play, oldest (lowest play) first.
std::vector<std::pair<long long, std::filesystem::path>> finished_records(const std::string& dir) {
  std::vector<std::pair<long long, std::filesystem::path>> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("play-", 0) != 0 || e.path().extension() != ".rsp") continue;
    try {
      out.emplace_back(std::stoll(name.substr(5)), e.path());
    } catch (const std::exception&) {
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

struct ScheduleJob::Session {
  schedule::Schedule sched;
  schedule::Plan plan;
  rig::RigConfig rig;
  std::string dir;
  std::string progress_path;
  std::string summary_path;
  std::vector<std::string> channels;
  std::size_t first_play = 0;
  // Feeder side.
  std::unique_ptr<schedule::PlanStream> stream;
  std::unique_ptr<rt::Handoff<StreamRow>> ring;
  std::size_t ring_capacity = 0;
  LoadedDrive loaded;
  StreamRow pending;
  bool has_pending = false;
  bool stream_ended = false;
  long long rows_pushed = 0;
  long long last_segment_play = -1;
  // Shared, under ScheduleJob::mutex_.
  std::deque<Segment> segments;
  bool running = false;
  bool started = false;
  std::uint32_t start_tick = 0;
  bool rested = false;
  std::string state = "playing";
  std::string end_reason;
  // Consumer side (under mutex_).
  Segment current;
  bool have_current = false;
  long long current_play = -1;
  long long current_sample = -1;
  long long rows_played = 0;
  std::unique_ptr<schedule::PlayStats> stats;
  std::set<int> references;  // the blocks whose first play's response is on disk
  std::unique_ptr<schedule::ResponseFileReader> reference_reader;  // this play's reference
  std::unique_ptr<schedule::ResponseFileWriter> reference_writer;  // or this play becoming one
  long long ticks_since_save = 0;
  long long plays_done = 0;  // of the whole plan, from the summary
  double drift_max = 0.0;
  long long warnings = 0;
  bool stop_asked = false;
  // The full record of every record_every-th play (responses, then commands), while it plays.
  std::unique_ptr<io::Rpc3StreamWriter> record;
  std::vector<double> frame;
  long long records_dropped = 0;
};

ScheduleJob::ScheduleJob(const rig::RigConfig& rig, RequestBoard& board, const EngineStatus& status,
                         std::chrono::milliseconds answer_timeout, std::function<void(const std::string&)> log)
    : rig_(rig), board_(board), status_(status), answer_timeout_(answer_timeout), log_(std::move(log)) {}

ScheduleJob::~ScheduleJob() {
  abandon();
  if (feeder_.joinable()) feeder_.join();
}

void ScheduleJob::abandon() { abandoned_.store(true); }

bool ScheduleJob::idle() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !session_ || !session_->running;
}

std::string ScheduleJob::schedule_dir() const { return (std::filesystem::path(rig_.recording_dir) / "schedule").string(); }

std::string ScheduleJob::progress_path() const {
  return (std::filesystem::path(rig_.recording_dir) / "schedule" / "progress").string();
}

namespace {

// Reads, unrolls, measures and checks; throws with the reason.
// The checked drives' rows go to `dir` (the schedule's state folder), to be played from there.
std::unique_ptr<ScheduleJob::Session> prepare(const rig::RigConfig& rig, const std::string& path, const std::string& dir) {
  auto s = std::make_unique<ScheduleJob::Session>();
  s->dir = dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  s->sched = schedule::load_schedule(path);
  s->plan = schedule::make_plan(s->sched);
  schedule::measure_blocks(s->plan);
  if (const auto refusal = schedule::check_plan(s->plan, rig, dir)) throw std::runtime_error(refusal->message());
  s->rig = rig;
  for (const rig::ResponseChannelConfig& c : rig.responses) s->channels.push_back(c.name);
  return s;
}

}  // namespace

std::string ScheduleJob::run(const std::string& schedule_path) {
  if (refusing_.load()) return "refused the daemon is shutting down";
  if (rig_.recording_dir.empty()) return "refused schedules keep their progress and summaries in recording.directory, which is not set";
  if (!std::filesystem::path(schedule_path).is_absolute()) {
    return "refused give the schedule's absolute path (the daemon reads it, not the client): " + schedule_path;
  }
  std::lock_guard<std::mutex> one_at_a_time(starting_);
  if (!idle()) return "refused a schedule is playing (rigdrive schedule stop)";
  std::unique_ptr<Session> s;
  try {
    s = prepare(rig_, schedule_path, schedule_dir());
  } catch (const std::exception& e) {
    return std::string("refused ") + e.what();
  }
  s->dir = (std::filesystem::path(rig_.recording_dir) / "schedule").string();
  std::error_code ec;
  std::filesystem::create_directories(s->dir, ec);
  for (std::size_t b = 0; b < s->plan.blocks.size(); ++b) std::filesystem::remove(reference_path(s->dir, static_cast<int>(b)), ec);
  s->progress_path = progress_path();
  s->summary_path = (std::filesystem::path(s->dir) / ("summary-" + rt::utc_stamp(std::time(nullptr)) + ".csv")).string();
  s->first_play = 0;
  return start(std::move(s));
}

std::string ScheduleJob::resume() {
  if (refusing_.load()) return "refused the daemon is shutting down";
  std::lock_guard<std::mutex> one_at_a_time(starting_);
  if (!idle()) return "refused a schedule is playing";
  schedule::Progress p;
  std::unique_ptr<Session> s;
  try {
    p = schedule::read_progress(progress_path());
    if (p.state == "done") return "refused the schedule " + p.schedule + " is complete (" + std::to_string(p.plays) + " plays)";
    s = prepare(rig_, p.schedule, schedule_dir());
  } catch (const std::exception& e) {
    return std::string("refused ") + e.what();
  }
  if (static_cast<long long>(s->plan.plays.size()) != p.plays) {
    return "refused " + p.schedule + " now unrolls to " + std::to_string(s->plan.plays.size()) + " plays, the interrupted run to " +
           std::to_string(p.plays) + ": it was changed; start it anew with rigdrive schedule run";
  }
  // The summary is the record of the plays made: go on after its last line (the progress file
  // may be one play behind when the daemon died between the two writes).
  long long next = p.next_play;
  const std::vector<long long> done = schedule::plays_in(p.summary);
  if (!done.empty()) next = std::max(next, *std::max_element(done.begin(), done.end()) + 1);
  s->dir = (std::filesystem::path(rig_.recording_dir) / "schedule").string();
  s->progress_path = progress_path();
  s->summary_path = p.summary;
  s->plays_done = static_cast<long long>(done.size());
  if (next >= p.plays) {
    p.state = "done";
    p.next_play = p.plays;
    schedule::write_progress(s->progress_path, p);
    return "refused the schedule " + p.schedule + " is complete (" + std::to_string(p.plays) + " plays)";
  }
  // The references of the entries' first plays, kept on disk when they were made.
  const auto m = static_cast<int>(s->channels.size());
  for (std::size_t b = 0; b < s->plan.blocks.size(); ++b) {
    if (schedule::reference_samples(reference_path(s->dir, static_cast<int>(b)), m) == s->plan.blocks[b].samples) {
      s->references.insert(static_cast<int>(b));
    }
  }
  s->first_play = static_cast<std::size_t>(next);
  return start(std::move(s));
}

// Pushes rows while the ring has room; done when the stream's last row is in the ring.
void ScheduleJob::feed(Session& s) {
  for (;;) {
    if (!s.has_pending) {
      if (s.stream_ended || s.ring->size_approx() + 1 >= s.ring_capacity) return;
      s.pending = StreamRow{};
      if (!s.stream->next(s.pending.setpoints_m)) {
        s.stream_ended = true;
        return;
      }
      s.pending.last = s.stream->last();
      const auto play = static_cast<long long>(s.stream->play());
      if (play != s.last_segment_play) {
        s.last_segment_play = play;
        std::lock_guard<std::mutex> lock(mutex_);
        s.segments.push_back(Segment{s.rows_pushed, play, s.stream->sample()});
      }
      s.has_pending = true;
      if (s.pending.last) s.stream_ended = true;
    }
    if (!s.ring->push(s.pending)) return;
    s.has_pending = false;
    ++s.rows_pushed;
  }
}

std::string ScheduleJob::start(std::unique_ptr<Session> s) {
  Session& sr = *s;
  const double fs = rig_.sample_rate_hz;
  sr.ring_capacity = static_cast<std::size_t>(std::clamp(std::ceil(5.0 * fs), 1024.0, 65536.0));
  sr.ring = std::make_unique<rt::Handoff<StreamRow>>(sr.ring_capacity);
  try {
    sr.stream = std::make_unique<schedule::PlanStream>(sr.plan, sr.rig, sr.first_play, sr.dir);
    feed(sr);
  } catch (const std::exception& e) {
    return std::string("refused ") + e.what();
  }
  sr.loaded.stream = sr.ring.get();
  sr.loaded.samples = sr.stream->total_rows();
  sr.loaded.actuators = static_cast<int>(rig_.actuators.size());
  schedule::Progress p{sr.sched.path, static_cast<long long>(sr.plan.plays.size()), static_cast<long long>(sr.first_play), 0,
                       sr.summary_path, "playing"};
  try {
    schedule::write_progress(sr.progress_path, p);
  } catch (const std::exception& e) {
    return std::string("refused cannot keep the progress: ") + e.what();
  }
  if (feeder_.joinable()) feeder_.join();  // the last schedule's, long finished (idle() held)
  const std::uint64_t arm_id = board_.submit(RequestKind::arm, &sr.loaded);
  if (arm_id == 0) return "refused the real-time loop's request queue is full";
  const std::optional<RequestOutcome> armed = board_.wait(arm_id, answer_timeout_);
  if (!armed) {
    // As the play job: a disarm right behind the arm, and the ring lives until it is handled.
    board_.forget(arm_id);
    const std::uint64_t disarm_id = board_.submit(RequestKind::disarm);
    while (disarm_id != 0 && !abandoned_.load() && !board_.wait(disarm_id, std::chrono::milliseconds(200))) {
    }
    board_.forget(disarm_id);
    return no_answer(RequestKind::arm, answer_timeout_, status_.state.load()) + "; the schedule is not played";
  }
  if (!armed->done) {
    const PlaybackState st = armed->before;
    return std::string("refused cannot arm in state ") + std::string(to_string(st)) +
           (st == PlaybackState::fault ? " (run `rigdrive reset`)" : "");
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    sr.running = true;
    session_ = std::move(s);
  }
  std::string failure;
  const std::optional<RequestOutcome> started =
      refusing_.load() ? std::nullopt : board_.ask(RequestKind::start, nullptr, answer_timeout_, failure);
  if (!started || !started->done) {
    board_.forget(board_.submit(RequestKind::disarm));
    board_.forget(board_.submit(RequestKind::stop));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      sr.started = true;  // the feeder below waits for rest, then lets the ring go
      sr.start_tick = status_.tick.load();
      sr.end_reason = "not_started";
    }
    feeder_ = std::thread([this, &sr] { feeder_main(sr); });
    if (refusing_.load()) return "refused the daemon is shutting down";
    return started ? "refused cannot start in state " + std::string(to_string(started->before)) : failure;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    sr.started = true;
    sr.start_tick = started->tick;
  }
  feeder_ = std::thread([this, &sr] { feeder_main(sr); });
  std::ostringstream out;
  out.precision(6);
  out << "ok schedule " << (sr.first_play == 0 ? "started" : "resumed") << " play=" << sr.first_play
      << " plays=" << sr.plan.plays.size() << " duration_s=" << static_cast<double>(sr.loaded.samples) / fs + rig_.ramp_in_s + rig_.ramp_out_s
      << " progress=" << sr.progress_path << " summary=" << sr.summary_path;
  return out.str();
}

// Keeps the ring filled until the engine is back at rest, then settles the progress.
void ScheduleJob::feeder_main(Session& s) {
  bool feeding = true;
  while (!abandoned_.load()) {
    if (feeding) {
      try {
        feed(s);
      } catch (const std::exception& e) {
        // A drive that cannot be read mid-run (removed, disk error): ramp out now rather than
        // run the ring dry; the progress stays at the play that was interrupted.
        log_(std::string("rigdrived: schedule: ") + e.what() + "; stopping");
        feeding = false;
        board_.forget(board_.submit(RequestKind::stop));
        std::lock_guard<std::mutex> lock(mutex_);
        s.end_reason = "drive_unreadable";
      }
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (s.rested) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const auto plays = static_cast<long long>(s.plan.plays.size());
  const bool complete = s.plays_done >= plays;
  if (s.end_reason.empty()) {
    const FaultCause f = status_.last_fault.load();
    s.end_reason = complete ? "complete" : (f != FaultCause::none ? "fault_" + std::string(to_string(f)) : "stopped");
  }
  s.state = complete ? "done" : "interrupted";
  try {
    const long long next = s.current_play >= 0 ? s.current_play + (s.current_sample + 1 >= s.plan.blocks[static_cast<std::size_t>(s.plan.plays[static_cast<std::size_t>(s.current_play)].block)].samples ? 1 : 0)
                                               : static_cast<long long>(s.first_play);
    schedule::write_progress(s.progress_path, schedule::Progress{s.sched.path, plays, complete ? plays : next, 0, s.summary_path, s.state});
  } catch (const std::exception& e) {
    log_(std::string("rigdrived: schedule: cannot keep the progress: ") + e.what());
  }
  log_("rigdrived: schedule " + s.sched.path + " ended (" + s.end_reason + ") after " + std::to_string(s.plays_done) + " of " +
       std::to_string(plays) + " plays");
  s.running = false;
}

void ScheduleJob::save_progress(Session& s, long long next_play, long long sample, const char* state) {
  try {
    schedule::write_progress(s.progress_path, schedule::Progress{s.sched.path, static_cast<long long>(s.plan.plays.size()), next_play,
                                                                 sample, s.summary_path, state});
  } catch (const std::exception& e) {
    log_(std::string("rigdrived: schedule: cannot keep the progress: ") + e.what());
  }
}

void ScheduleJob::play_done(Session& s, long long play) {
  const schedule::Play& p = s.plan.plays[static_cast<std::size_t>(play)];
  const schedule::Block& b = s.plan.blocks[static_cast<std::size_t>(p.block)];
  schedule::PlayRecord r{play, p.cycle, b.label, b.drive_text, b.level, p.repeat, p.pass, rt::utc_iso8601(std::time(nullptr))};
  try {
    schedule::append_play(s.summary_path, s.channels, r, *s.stats);
  } catch (const std::exception& e) {
    // Without its record a play cannot count: stop rather than run on unrecorded.
    log_(std::string("rigdrived: schedule: ") + e.what() + "; stopping");
    s.end_reason = "summary_unwritable";
    board_.forget(board_.submit(RequestKind::stop));
    return;
  }
  ++s.plays_done;
  if (s.record) finish_record(s, play);
  if (s.reference_writer) {
    try {
      s.reference_writer->commit();
      s.references.insert(p.block);
    } catch (const std::exception& e) {
      log_(std::string("rigdrived: schedule: cannot keep the reference response: ") + e.what());
    }
    s.reference_writer.reset();
  }
  const double drift = s.stats->max_drift();
  s.drift_max = std::max(s.drift_max, drift);
  const auto plays = static_cast<long long>(s.plan.plays.size());
  save_progress(s, play + 1, 0, play + 1 >= plays ? "done" : "playing");
  std::ostringstream why;
  why.precision(4);
  why << "play " << play << " (" << b.label << ") drifted " << drift << " from its first play";
  if (s.plan.drift_stop > 0.0 && drift > s.plan.drift_stop) {
    log_("rigdrived: schedule: " + why.str() + ", beyond drift_stop; stopping");
    ++s.warnings;
    s.end_reason = "drift";
    board_.forget(board_.submit(RequestKind::stop));
  } else if (s.plan.drift_warning > 0.0 && drift > s.plan.drift_warning) {
    ++s.warnings;
    log_("rigdrived: schedule: warning: " + why.str() + ", beyond drift_warning");
  }
}

void ScheduleJob::open_reference(Session& s, int block) {
  s.reference_reader.reset();
  s.reference_writer.reset();  // one of an unfinished play (a stop in between) is not a reference
  const int m = static_cast<int>(s.channels.size());
  const std::string path = reference_path(s.dir, block);
  schedule::PlayStats::Reference reference;
  schedule::PlayStats::Keep keep;
  try {
    if (s.references.count(block)) {
      s.reference_reader = std::make_unique<schedule::ResponseFileReader>(path, m);
      reference = [this, r = s.reference_reader.get(), failed = false](long long sample) mutable -> const float* {
        if (failed) return nullptr;
        try {
          return r->row(sample);
        } catch (const std::exception& e) {
          failed = true;
          log_(std::string("rigdrived: schedule: the drift reference stopped: ") + e.what());
          return nullptr;
        }
      };
    } else {
      s.reference_writer = std::make_unique<schedule::ResponseFileWriter>(path, m);
      keep = [w = s.reference_writer.get()](const float* row) { w->add(row); };
    }
  } catch (const std::exception& e) {
    log_(std::string("rigdrived: schedule: no drift reference for this play: ") + e.what());
  }
  s.stats = std::make_unique<schedule::PlayStats>(m, std::move(reference), std::move(keep));
}

void ScheduleJob::start_record(Session& s, long long play) {
  std::vector<signal::ChannelInfo> channels;
  for (const rig::ResponseChannelConfig& c : rig_.responses) channels.push_back({c.name, c.unit});
  for (const rig::ActuatorConfig& a : rig_.actuators) channels.push_back({a.name + "_COMMAND", "m"});
  io::Rpc3StreamOptions o;
  o.operation = "rigdrived schedule";
  o.reserve_samples = s.plan.blocks[static_cast<std::size_t>(s.plan.plays[static_cast<std::size_t>(play)].block)].samples;
  o.extra.set("RIGDRIVE_SCHEDULE_PLAY", std::to_string(play));
  try {
    s.record = std::make_unique<io::Rpc3StreamWriter>(record_path(s.dir, play), channels, rig_.sample_rate_hz, o);
    s.frame.assign(channels.size(), 0.0);
  } catch (const std::exception& e) {
    log_(std::string("rigdrived: schedule: no full record of play ") + std::to_string(play) + ": " + e.what());
  }
}

// Closes the play's full record, then drops the oldest records beyond the budget, saying so.
void ScheduleJob::finish_record(Session& s, long long play) {
  try {
    s.record->close();
  } catch (const std::exception& e) {
    log_(std::string("rigdrived: schedule: the full record of play ") + std::to_string(play) + " is lost: " + e.what());
  }
  s.record.reset();
  const auto budget = static_cast<std::uintmax_t>(s.plan.record_budget_mb * 1024.0 * 1024.0);
  auto records = finished_records(s.dir);
  std::uintmax_t total = 0;
  std::error_code ec;
  for (const auto& [k, f] : records) total += std::filesystem::file_size(f, ec);
  for (std::size_t i = 0; total > budget && i + 1 < records.size(); ++i) {
    const std::uintmax_t size = std::filesystem::file_size(records[i].second, ec);
    if (!std::filesystem::remove(records[i].second, ec)) continue;
    total -= size;
    ++s.records_dropped;
    log_("rigdrived: schedule: dropped the full record of play " + std::to_string(records[i].first) +
         " (the records are over record_budget_mb; the newest are kept)");
  }
}

void ScheduleJob::add(const TickRecord& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!session_ || !session_->running || !session_->started) return;
  Session& s = *session_;
  if ((r.state == PlaybackState::idle || r.state == PlaybackState::fault) && r.tick > s.start_tick) s.rested = true;
  if (r.drive_index < 0) return;
  while (!s.segments.empty() && s.segments.front().first_row <= r.drive_index) {
    s.current = s.segments.front();
    s.segments.pop_front();
    s.have_current = true;
  }
  if (!s.have_current) return;
  s.rows_played = r.drive_index + 1;
  const long long play = s.current.play;
  const long long sample = s.current.first_sample + (r.drive_index - s.current.first_row);
  const schedule::Play& p = s.plan.plays[static_cast<std::size_t>(play)];
  if (play != s.current_play) {
    s.current_play = play;
    open_reference(s, p.block);
    s.record.reset();  // an unfinished one (a stop in between) stays as its .partial file
    if (s.plan.record_every > 0 && play % s.plan.record_every == 0) start_record(s, play);
  }
  s.current_sample = sample;
  if (sample < 0) return;  // a join into the play: not the drive's response
  s.stats->add(sample, r.response, r.complete);
  if (s.record) {
    const std::size_t m = s.channels.size();
    for (std::size_t j = 0; j < m; ++j) s.frame[j] = r.response[j];
    for (std::size_t a = 0; a < rig_.actuators.size(); ++a) s.frame[m + a] = r.command_m[a];
    try {
      s.record->append(s.frame);
    } catch (const std::exception& e) {
      log_(std::string("rigdrived: schedule: the full record of play ") + std::to_string(play) + " stops: " + e.what());
      s.record.reset();
    }
  }
  if (sample + 1 == s.plan.blocks[static_cast<std::size_t>(p.block)].samples) {
    play_done(s, play);
    s.ticks_since_save = 0;
  } else if (++s.ticks_since_save >= static_cast<long long>(rig_.sample_rate_hz)) {
    s.ticks_since_save = 0;
    save_progress(s, play, sample, "playing");
    if (s.record) {
      try {
        s.record->flush();
      } catch (const std::exception& e) {
        log_(std::string("rigdrived: schedule: the full record of play ") + std::to_string(play) + " stops: " + e.what());
        s.record.reset();
      }
    }
  }
}

std::string ScheduleJob::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!session_ || !session_->running) return "refused no schedule is playing";
    session_->end_reason = "stopped";
  }
  std::string failure;
  const std::optional<RequestOutcome> o = board_.ask(RequestKind::stop, nullptr, answer_timeout_, failure);
  return o ? reply_to(*o) : failure;
}

ScheduleSnapshot ScheduleJob::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ScheduleSnapshot n;
  if (!session_) {
    try {
      const schedule::Progress p = schedule::read_progress(progress_path());
      n.from_progress_file = true;
      n.state = p.state == "done" ? "done" : "interrupted";
      n.schedule = p.schedule;
      n.plays = p.plays;
      n.next_play = p.next_play;
    } catch (const std::exception&) {
    }
    return n;
  }
  const Session& s = *session_;
  const double fs = rig_.sample_rate_hz;
  n.state = s.running ? "playing" : s.state;
  n.schedule = s.sched.path;
  n.plays = static_cast<long long>(s.plan.plays.size());
  n.plays_done = s.plays_done;
  n.play = s.current_play;
  if (s.current_play >= 0) {
    const schedule::Play& p = s.plan.plays[static_cast<std::size_t>(s.current_play)];
    n.entry = s.plan.blocks[static_cast<std::size_t>(p.block)].label;
    n.cycle = p.cycle;
    n.repeat = p.repeat;
    n.sample = s.current_sample;
  }
  n.elapsed_s = static_cast<double>(s.rows_played) / fs;
  n.remaining_s = s.running ? static_cast<double>(s.loaded.samples - s.rows_played) / fs + rig_.ramp_out_s : 0.0;
  n.drift_max = s.drift_max;
  n.warnings = s.warnings;
  n.records_dropped = s.records_dropped;
  if (!s.running) n.end_reason = s.end_reason.empty() ? "?" : s.end_reason;
  return n;
}

std::string ScheduleJob::status_fields() const {
  const ScheduleSnapshot n = snapshot();
  std::ostringstream out;
  out.precision(6);
  out << " schedule=" << n.state;
  if (n.state == "none") return out.str();
  out << " schedule_plays=" << n.plays;
  if (n.from_progress_file) {
    out << " schedule_next_play=" << n.next_play;
    return out.str();
  }
  out << " schedule_plays_done=" << n.plays_done;
  if (n.play >= 0) {
    out << " schedule_play=" << n.play << " schedule_entry=" << n.entry << " schedule_cycle=" << n.cycle
        << " schedule_repeat=" << n.repeat << " schedule_sample=" << n.sample;
  }
  out << " schedule_elapsed_s=" << n.elapsed_s << " schedule_remaining_s=" << n.remaining_s
      << " schedule_drift_max=" << n.drift_max << " schedule_warnings=" << n.warnings
      << " schedule_records_dropped=" << n.records_dropped;
  if (!n.end_reason.empty()) out << " schedule_end=" << n.end_reason;
  return out.str();
}

}  // namespace rigdrive::daemon
