#pragma once
// The one exception type of io/: a file could not be read or written, or its content is not what
// its format says. The message always names the file, the problem and where (key, record, byte
// offset, line, column), so a rig engineer can find the fault without a debugger.

#include <stdexcept>
#include <string>

namespace rigdrive::io {

class FileError : public std::runtime_error {
 public:
  // `path` is the file (or a caller-chosen name for an in-memory buffer); `problem` says what is
  // wrong and where. what() is "<path>: <problem>".
  FileError(std::string path, std::string problem)
      : std::runtime_error(path + ": " + problem), path_(std::move(path)), problem_(std::move(problem)) {}

  const std::string& path() const { return path_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string path_;
  std::string problem_;
};

}  // namespace rigdrive::io
