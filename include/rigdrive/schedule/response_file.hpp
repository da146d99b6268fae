#pragma once
// A play's response on disk, float32, sample-major (channels values per sample): the reference
// each later play of the same entry is compared against for drift. Written row by row as the
// first play goes and read back a chunk at a time, so a schedule's memory does not grow with its
// drives' length. The writer makes `path.part` and renames it to `path` only when the play
// ended whole (commit), synced: a reference is a whole play or none.

#include <cstdio>
#include <string>
#include <vector>

namespace rigdrive::schedule {

class ResponseFileWriter {
 public:
  ResponseFileWriter(std::string path, int channels);  // throws io::FileError
  ~ResponseFileWriter();                               // without commit(): the .part file is removed
  ResponseFileWriter(const ResponseFileWriter&) = delete;
  ResponseFileWriter& operator=(const ResponseFileWriter&) = delete;
  // A write error is kept, not thrown (the play goes on without its reference); commit says it.
  void add(const float* row);
  long long samples() const { return samples_; }
  void commit();  // flush, fsync, rename to the path; throws io::FileError

 private:
  void flush();
  std::string path_;
  int channels_;
  int fd_ = -1;
  std::vector<float> buffer_;
  long long samples_ = 0;
  std::string error_;  // the first write error
};

class ResponseFileReader {
 public:
  // Throws io::FileError when the file is missing or its size is not whole samples.
  ResponseFileReader(std::string path, int channels, long long chunk_samples = 4096);
  ~ResponseFileReader();
  ResponseFileReader(const ResponseFileReader&) = delete;
  ResponseFileReader& operator=(const ResponseFileReader&) = delete;
  long long samples() const { return samples_; }
  // The row of `sample` (channels floats), nullptr outside the file. Fastest in sample order.
  const float* row(long long sample);

 private:
  std::string path_;
  int channels_;
  long long chunk_;
  int fd_ = -1;
  long long samples_ = 0;
  long long first_ = 0;  // the buffer's first sample
  long long count_ = 0;  // samples in the buffer
  std::vector<float> buffer_;
};

// The samples of a reference file of `channels` channels, or -1 when it is missing or not whole.
long long reference_samples(const std::string& path, int channels);

}  // namespace rigdrive::schedule
