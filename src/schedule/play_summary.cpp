#include "rigdrive/schedule/play_summary.hpp"

#include "rigdrive/io/file_error.hpp"
#include "rigdrive/signal/damage.hpp"
#include "rigdrive/signal/rainflow.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace rigdrive::schedule {

PlayStats::PlayStats(int channels, Reference reference, Keep keep)
    : channels_(channels),
      reference_(std::move(reference)),
      keep_(std::move(keep)),
      sum_sq_(static_cast<std::size_t>(channels), 0.0),
      peak_(static_cast<std::size_t>(channels), 0.0),
      err_sq_(static_cast<std::size_t>(channels), 0.0),
      ref_sq_(static_cast<std::size_t>(channels), 0.0),
      turning_(static_cast<std::size_t>(channels)),
      direction_(static_cast<std::size_t>(channels), 0),
      extreme_(static_cast<std::size_t>(channels), 0.0),
      first_(static_cast<std::size_t>(channels), 0.0) {}

void PlayStats::add(long long sample, const float* response, bool complete) {
  ++samples_;
  if (!complete) ++lost_;
  const float* ref_row = reference_ ? reference_(sample) : nullptr;
  if (keep_) keep_(response);
  for (int c = 0; c < channels_; ++c) {
    const double x = response[c];
    const auto i = static_cast<std::size_t>(c);
    sum_sq_[i] += x * x;
    peak_[i] = std::max(peak_[i], std::fabs(x));
    if (ref_row != nullptr) {
      const double ref = ref_row[c];
      err_sq_[i] += (x - ref) * (x - ref);
      ref_sq_[i] += ref * ref;
    }
    // signal::turning_points, gate 0, one sample at a time.
    std::vector<double>& tp = turning_[i];
    int& dir = direction_[i];
    double& ext = extreme_[i];
    if (!std::isfinite(x)) continue;  // a DAQ's NaN is no turning point
    if (tp.empty()) {
      tp.push_back(x);
      first_[i] = x;
      ext = x;
    } else if (dir == 0) {
      if (x > first_[i]) {
        dir = 1;
        ext = x;
      } else if (x < first_[i]) {
        dir = -1;
        ext = x;
      }
    } else if (dir > 0) {
      if (x > ext) {
        ext = x;
      } else if (x < ext) {
        tp.push_back(ext);
        dir = -1;
        ext = x;
      }
    } else {
      if (x < ext) {
        ext = x;
      } else if (x > ext) {
        tp.push_back(ext);
        dir = 1;
        ext = x;
      }
    }
  }
}

double PlayStats::rms(int c) const {
  return samples_ > 0 ? std::sqrt(sum_sq_[static_cast<std::size_t>(c)] / static_cast<double>(samples_)) : 0.0;
}

double PlayStats::drift(int c) const {
  const auto i = static_cast<std::size_t>(c);
  if (reference_ == nullptr || ref_sq_[i] <= 0.0) return 0.0;
  return std::sqrt(err_sq_[i] / ref_sq_[i]);
}

double PlayStats::max_drift() const {
  double m = 0.0;
  for (int c = 0; c < channels_; ++c) m = std::max(m, drift(c));
  return m;
}

std::vector<double> PlayStats::damage(int c) const {
  const auto i = static_cast<std::size_t>(c);
  std::vector<double> points = turning_[i];
  if (direction_[i] != 0) points.push_back(extreme_[i]);
  const Eigen::VectorXd d = signal::pseudo_damage(signal::rainflow_turning_points(points, signal::RainflowResidue::HalfCycles),
                                                  signal::default_damage_exponents());
  return std::vector<double>(d.data(), d.data() + d.size());
}

namespace {

std::string number_text(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

void write_synced(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw io::FileError(path, std::string("cannot open for appending: ") + std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      throw io::FileError(path, std::string("cannot append: ") + std::strerror(e));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    throw io::FileError(path, std::string("cannot sync: ") + std::strerror(e));
  }
  ::close(fd);
}

}  // namespace

void append_play(const std::string& path, const std::vector<std::string>& channels, const PlayRecord& r,
                 const PlayStats& s) {
  std::ostringstream out;
  out.precision(9);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || st.st_size == 0) {
    out << "play,cycle,entry,drive,level,repeat,pass,samples,lost_ticks,end_utc";
    for (const std::string& c : channels) {
      out << "," << csv_text(c + "_rms") << "," << csv_text(c + "_peak") << "," << csv_text(c + "_drift");
      for (const double b : signal::default_damage_exponents()) out << "," << csv_text(c + "_damage_b" + number_text(b));
    }
    out << "\n";
  }
  out << r.play << "," << r.cycle << "," << csv_text(r.entry) << "," << csv_text(r.drive) << "," << r.level << ","
      << r.repeat << "," << r.pass << "," << s.samples() << "," << s.lost() << "," << r.utc;
  for (int c = 0; c < s.channels(); ++c) {
    out << "," << s.rms(c) << "," << s.peak(c) << "," << s.drift(c);
    for (const double d : s.damage(c)) out << "," << d;
  }
  out << "\n";
  write_synced(path, out.str());
}

std::vector<long long> plays_in(const std::string& path) {
  std::vector<long long> plays;
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  // Whole lines only (a crash mid-append may leave one without its newline), after the header.
  std::size_t at = text.find('\n');
  while (at != std::string::npos) {
    const std::size_t begin = at + 1;
    at = text.find('\n', begin);
    if (at == std::string::npos) break;
    std::size_t end = begin;
    while (end < at && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
    if (end > begin && end < at && text[end] == ',') plays.push_back(std::stoll(text.substr(begin, end - begin)));
  }
  return plays;
}

}  // namespace rigdrive::schedule
