// Runs one of the project's programs (from the build directory) and captures what it printed.
#pragma once
#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace dgtest {

struct ProgramResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr, interleaved
};

// A shell command line (e.g. mpirun with a program), its stderr into the output.
inline ProgramResult run_command(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  ProgramResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline ProgramResult run_program(const std::string& program, const std::string& args) {
  return run_command(std::string(DG_BINARY_DIR) + "/" + program + " " + args);
}

}  // namespace dgtest
