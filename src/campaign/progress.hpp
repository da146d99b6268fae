#pragma once
// The campaign's progress lines: printed and appended to progress.log with the seconds since the
// start, so the log on disk reads as the terminal did.

#include <Eigen/Core>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>

namespace rigdrive::campaign {

class Progress {
 public:
  Progress(std::ostream& out, const std::filesystem::path& log) : out_(out), log_(log, std::ios::app) {}
  void say(const std::string& s) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "[%7.1f s] ", seconds());
    out_ << stamp << s << "\n" << std::flush;
    log_ << stamp << s << "\n" << std::flush;
  }
  // Text as it is (tables), without the stamp.
  void table(const std::string& s) {
    out_ << s << std::flush;
    log_ << s << std::flush;
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::ostream& out_;
  std::ofstream log_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

inline std::string format(const char* fmt, auto... args) {
  char b[512];
  std::snprintf(b, sizeof b, fmt, args...);
  return b;
}

// m_i (or any per-channel ratio) as "0.1234 0.0567".
inline std::string m_text(const Eigen::VectorXd& m) {
  std::string s;
  for (Eigen::Index i = 0; i < m.size(); ++i) s += format("%s%.4f", i ? " " : "", m[i]);
  return s;
}

}  // namespace rigdrive::campaign
