// Runs a command-line tool from a test: its exit code, standard output and standard error.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace victor::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Single-quotes an argument for /bin/sh.
inline std::string shell_quote(const std::string& arg) {
  std::string q = "'";
  for (char c : arg) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs the /bin/sh command line `command_line` (its words quoted as the shell reads them) with `input` on
// standard input.
inline CommandResult run_shell(const std::string& command_line, const std::string& input = "") {
  const auto dir = std::filesystem::temp_directory_path() / ("victor-cmd-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto in = dir / "in", out = dir / "out", err = dir / "err";
  std::ofstream(in, std::ios::binary) << input;
  const std::string cmd = command_line + " <" + shell_quote(in.string()) + " >" + shell_quote(out.string()) + " 2>" +
                          shell_quote(err.string());
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(out), read_file(err)};
}

// Runs `program args...` with `input` on standard input.
inline CommandResult run_command(const std::string& program, const std::vector<std::string>& args,
                                 const std::string& input = "") {
  std::string cmd = shell_quote(program);
  for (const auto& a : args) cmd += " " + shell_quote(a);
  return run_shell(cmd, input);
}

}  // namespace victor::test
