// Runs victor-toyworld from the tests of the areas that build it (victor_test_area defines VICTOR_TOYWORLD_CLI).
#pragma once

#include <fstream>
#include <string>

#include "support/command.hpp"
#include "support/refusal.hpp"

namespace victor::test {

// The shell command line of victor-toyworld with the arguments `args`.
inline std::string toyworld_command(const std::string& args) { return std::string(VICTOR_TOYWORLD_CLI) + " " + args; }

// The exit code of the victor-toyworld command line `args`; its standard output is written to the file `out`.
inline int run_toyworld(const std::string& args, const std::string& out = "/dev/null") {
  const CommandResult r = run_shell(toyworld_command(args));
  std::ofstream(out, std::ios::binary) << r.out;
  return r.exit_code;
}

// check_refused for the victor-toyworld command line `args`.
inline void refused(const std::string& args, int code, const std::string& fault) {
  check_refused(toyworld_command(args), code, fault);
}

}  // namespace victor::test
