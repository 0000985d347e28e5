#pragma once
// Test helper: run the real `pickcell` binary (PICKCELL_BIN) as an engineer would.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace pickcell::test {

/// What a command printed (stdout and stderr together) and how it exited.
struct CliRun {
  int exit_code;
  std::string output;
};

/// Runs the pickcell binary with `args`, behind `wrapper` (e.g. "timeout 60 ").
inline CliRun run_cli(const std::string& args, const std::string& wrapper = "") {
  const std::string command = wrapper + std::string(PICKCELL_BIN) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer;
  while (std::size_t n = fread(buffer.data(), 1, buffer.size(), pipe))
    output.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

}  // namespace pickcell::test
