#pragma once
// Runs a shell command for the CLI tests and returns its exit code and its stdout + stderr.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace phasebench::testing {
struct CommandResult {
  int code;
  std::string out;
};
inline CommandResult run_shell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  return {WEXITSTATUS(st), out};
}
// The phasebench binary under test with these arguments.
inline CommandResult run_phasebench(const std::string& args) { return run_shell(std::string(PHASEBENCH_BINARY) + " " + args); }
}  // namespace phasebench::testing
