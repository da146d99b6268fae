#include "rigdrive/schedule/response_file.hpp"

#include "rigdrive/io/file_error.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace rigdrive::schedule {

namespace {

constexpr std::size_t kWriteRows = 4096;

void write_all(int fd, const void* data, std::size_t bytes, const std::string& path) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw io::FileError(path, std::string("cannot write: ") + std::strerror(errno));
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
}

}  // namespace

ResponseFileWriter::ResponseFileWriter(std::string path, int channels) : path_(std::move(path)), channels_(channels) {
  const std::string part = path_ + ".part";
  fd_ = ::open(part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640);
  if (fd_ < 0) throw io::FileError(part, std::string("cannot create: ") + std::strerror(errno));
  buffer_.reserve(kWriteRows * static_cast<std::size_t>(channels_));
}

ResponseFileWriter::~ResponseFileWriter() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink((path_ + ".part").c_str());
  }
}

void ResponseFileWriter::add(const float* row) {
  buffer_.insert(buffer_.end(), row, row + channels_);
  ++samples_;
  if (buffer_.size() >= kWriteRows * static_cast<std::size_t>(channels_)) flush();
}

void ResponseFileWriter::flush() {
  if (error_.empty()) {
    try {
      write_all(fd_, buffer_.data(), buffer_.size() * sizeof(float), path_ + ".part");
    } catch (const io::FileError& e) {
      error_ = e.problem();
    }
  }
  buffer_.clear();
}

void ResponseFileWriter::commit() {
  const std::string part = path_ + ".part";
  flush();
  if (!error_.empty()) throw io::FileError(part, error_);
  if (::fsync(fd_) != 0) throw io::FileError(part, std::string("cannot sync: ") + std::strerror(errno));
  ::close(fd_);
  fd_ = -1;
  if (std::rename(part.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    ::unlink(part.c_str());
    throw io::FileError(path_, std::string("cannot rename the finished reference into place: ") + std::strerror(e));
  }
}

long long reference_samples(const std::string& path, int channels) {
  struct stat st{};
  if (channels <= 0 || ::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return -1;
  const auto row_bytes = static_cast<long long>(channels) * static_cast<long long>(sizeof(float));
  if (st.st_size % row_bytes != 0) return -1;
  return st.st_size / row_bytes;
}

ResponseFileReader::ResponseFileReader(std::string path, int channels, long long chunk_samples)
    : path_(std::move(path)), channels_(channels), chunk_(chunk_samples > 0 ? chunk_samples : 4096) {
  samples_ = reference_samples(path_, channels_);
  if (samples_ < 0) throw io::FileError(path_, "missing, or not whole samples of " + std::to_string(channels_) + " float32 channels");
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw io::FileError(path_, std::string("cannot open: ") + std::strerror(errno));
  buffer_.resize(static_cast<std::size_t>(chunk_ * channels_));
}

ResponseFileReader::~ResponseFileReader() {
  if (fd_ >= 0) ::close(fd_);
}

const float* ResponseFileReader::row(long long sample) {
  if (sample < 0 || sample >= samples_) return nullptr;
  if (sample < first_ || sample >= first_ + count_) {
    const long long n = std::min(chunk_, samples_ - sample);
    const auto row_bytes = static_cast<std::size_t>(channels_) * sizeof(float);
    auto* p = reinterpret_cast<char*>(buffer_.data());
    std::size_t want = static_cast<std::size_t>(n) * row_bytes;
    auto offset = static_cast<off_t>(sample) * static_cast<off_t>(row_bytes);
    while (want > 0) {
      const ssize_t got = ::pread(fd_, p, want, offset);
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) throw io::FileError(path_, "cannot read sample " + std::to_string(sample) + ": " +
                                                   (got < 0 ? std::strerror(errno) : "the file became shorter"));
      p += got;
      want -= static_cast<std::size_t>(got);
      offset += got;
    }
    first_ = sample;
    count_ = n;
  }
  return buffer_.data() + static_cast<std::size_t>((sample - first_) * channels_);
}

}  // namespace rigdrive::schedule
