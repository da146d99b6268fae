#pragma once
// Runs a program as a rig engineer would, from a shell, and captures what it says: the CLI tests
// hold the real binaries to their exit codes and messages.
#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace rigdrive::test {

struct ProgramRun {
  int status;          // exit code, -1 when it did not exit normally
  std::string output;  // stdout and stderr
};

inline ProgramRun run_program(const std::string& command_line) {
  const std::string cmd = command_line + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace rigdrive::test
