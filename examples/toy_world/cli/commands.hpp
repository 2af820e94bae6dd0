// The victor-toyworld subcommand table. To add a subcommand, add one source file to this folder
// (it is globbed into the executable) that defines `int run(const std::vector<std::string>& args)`
// and registers it:
//
//   VICTOR_TOYWORLD_COMMAND(train_reward, {"train-reward", "train the reward model on motion videos",
//                                          "--data DIR --out MODEL.safetensors [--steps N]", run});
//
// Parse options with cli::Args (args.hpp): a bad or missing option throws cli::usage_error, which
// main turns into exit code 2 and the command's usage; any other victor::error becomes exit code 1.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace victor::toyworld::cli {

struct Command {
  std::string_view name;     // e.g. "make-dataset"
  std::string_view summary;  // one line for the command list
  std::string_view usage;    // options, after "victor-toyworld <name> "
  int (*run)(const std::vector<std::string>& args);  // args after the name; returns the exit code
};

inline std::vector<Command>& command_table() {
  static std::vector<Command> table;
  return table;
}

struct Registration {
  explicit Registration(Command c) { command_table().push_back(c); }
};

}  // namespace victor::toyworld::cli

#define VICTOR_TOYWORLD_COMMAND(id, ...) \
  static const ::victor::toyworld::cli::Registration victor_toyworld_command_##id{::victor::toyworld::cli::Command __VA_ARGS__}
