// victor-toyworld: the toy world's command-line tool; subcommands register themselves in
// commands.hpp's table, one source file each.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "victor/error.hpp"

namespace {
using victor::toyworld::cli::command_table;

void print_commands(std::FILE* out) {
  std::fprintf(out, "usage: victor-toyworld <command> [options]\n\ncommands:\n");
  for (const auto& c : command_table())
    std::fprintf(out, "  %-14s %.*s\n", std::string(c.name).c_str(), int(c.summary.size()), c.summary.data());
  std::fprintf(out, "\nrun 'victor-toyworld <command> --help' for its options\n");
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_commands(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_commands(stdout);
    return 0;
  }
  for (const auto& c : command_table()) {
    if (c.name != name) continue;
    const std::vector<std::string> args(argv + 2, argv + argc);
    const std::string usage = "usage: victor-toyworld " + name + " " + std::string(c.usage) + "\n";
    if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
      std::fputs(usage.c_str(), stdout);
      return 0;
    }
    try {
      return c.run(args);
    } catch (const victor::toyworld::cli::usage_error& e) {
      std::fprintf(stderr, "victor-toyworld %s: %s\n%s", name.c_str(), e.what(), usage.c_str());
      return 2;
    } catch (const victor::error& e) {
      std::fprintf(stderr, "victor-toyworld %s: %s\n", name.c_str(), e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "victor-toyworld %s: unexpected error: %s\n", name.c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "victor-toyworld: unknown command \"%s\"\n\n", name.c_str());
  print_commands(stderr);
  return 2;
}
