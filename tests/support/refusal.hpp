// Checks a command-line refusal: its exit code, and that its message says what was at fault.
#pragma once

#include <catch2/catch.hpp>

#include <string>

#include "support/command.hpp"

namespace victor::test {

// Runs `command_line` and checks that it exits with `code` and that the first line of its standard error names
// `fault` (the option, value or file refused). Only the first line: victor-toyworld follows a usage error with
// the command's usage, which names every option.
inline void check_refused(const std::string& command_line, int code, const std::string& fault) {
  const CommandResult r = run_shell(command_line);
  const std::string first_line = r.err.substr(0, r.err.find('\n'));
  INFO(command_line << "\nits standard error: " << r.err);
  CHECK(r.exit_code == code);
  CHECK(first_line.find(fault) != std::string::npos);
}

}  // namespace victor::test
