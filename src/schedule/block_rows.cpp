#include "rigdrive/schedule/block_rows.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/schedule/schedule_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <span>

namespace rigdrive::schedule {

std::string block_rows_path(const std::string& dir, int block) { return dir + "/block-" + std::to_string(block) + ".f64"; }

void write_block_rows(const std::string& path, const signal::TimeHistory& scaled, const std::vector<Eigen::Index>& columns) {
  std::vector<double> rows;
  rows.reserve(static_cast<std::size_t>(scaled.samples()) * columns.size());
  for (Eigen::Index k = 0; k < scaled.samples(); ++k) {
    for (const Eigen::Index c : columns) rows.push_back(scaled(k, c));
  }
  io::write_file_atomically(path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(rows.data()),
                                                                rows.size() * sizeof(double)));
}

BlockRows::BlockRows(std::string path, int actuators, long long samples, long long chunk_rows)
    : path_(std::move(path)), actuators_(actuators), samples_(samples), chunk_rows_(std::max(1LL, chunk_rows)) {
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw ScheduleError(path_ + ": cannot open the checked drive: " + std::strerror(errno));
  struct stat st {};
  const long long want = samples_ * actuators_ * static_cast<long long>(sizeof(double));
  if (::fstat(fd_, &st) != 0 || st.st_size != want) {
    ::close(fd_);
    fd_ = -1;
    throw ScheduleError(path_ + ": the checked drive has " + std::to_string(st.st_size) + " bytes, not " + std::to_string(want));
  }
  chunk_.resize(static_cast<std::size_t>(chunk_rows_ * actuators_));
}

BlockRows::~BlockRows() {
  if (fd_ >= 0) ::close(fd_);
}

const double* BlockRows::row(long long k) {
  if (k < first_ || k >= first_ + count_) {
    first_ = k;
    count_ = std::min(chunk_rows_, samples_ - k);
    const auto bytes = static_cast<std::size_t>(count_ * actuators_) * sizeof(double);
    const auto offset = static_cast<off_t>(k * actuators_ * static_cast<long long>(sizeof(double)));
    std::size_t done = 0;
    while (done < bytes) {
      const ssize_t n = ::pread(fd_, reinterpret_cast<char*>(chunk_.data()) + done, bytes - done, offset + static_cast<off_t>(done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        count_ = 0;
        throw ScheduleError(path_ + ": cannot read the checked drive at row " + std::to_string(k) + ": " +
                            (n == 0 ? std::string("end of file") : std::string(std::strerror(errno))));
      }
      done += static_cast<std::size_t>(n);
    }
  }
  return chunk_.data() + (k - first_) * actuators_;
}

}  // namespace rigdrive::schedule
