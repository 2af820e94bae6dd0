// victor-task: the task-knowledge tools of the core issue on the command line.
//   decompose | validate | prompt | demo; exit 2 for bad usage, 1 for unreadable or invalid input.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <victor/victor.hpp>

#include "common/oracle_episode.hpp"

namespace {

constexpr const char* usage_text =
    "usage: victor-task decompose [--schema paper-sim|xskill|FILE] [--initial OBJECT=STATE]... [--] \"instruction\"\n"
    "       victor-task validate  [--schema paper-sim|xskill|FILE] FILE|-\n"
    "       victor-task prompt    [--schema paper-sim|xskill|FILE] [--initial OBJECT=STATE]... [--] \"instruction\"\n"
    "       victor-task demo      [--schema paper-sim|xskill|FILE] [--initial OBJECT=STATE]... [--] [\"instruction\"]\n"
    "STATE is the full description, e.g. drawer=\"The drawer is open\"; objects not named start in the\n"
    "schema's default state.\n";

struct usage_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Arguments {
  std::string command;
  std::string schema = "paper-sim";
  std::vector<std::string> initial;
  std::vector<std::string> positional;
};

Arguments parse(int argc, char** argv) {
  if (argc < 2) throw usage_error("missing command");
  Arguments a;
  a.command = argv[1];
  bool options = true;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (options && arg == "--") {
      options = false;
    } else if (options && (arg == "--schema" || arg == "--initial")) {
      if (i + 1 >= argc) throw usage_error(arg + " needs a value");
      (arg == "--schema" ? a.schema : a.initial.emplace_back()) = argv[++i];
    } else if (options && arg.size() > 1 && arg[0] == '-' && arg != "-") {
      throw usage_error("unknown option " + arg);
    } else {
      a.positional.push_back(arg);
    }
  }
  return a;
}

victor::ObjectStates initial_states(const victor::Schema& s, const std::vector<std::string>& assignments) {
  victor::ObjectStates states = s.default_states();
  for (const auto& a : assignments) {
    const auto eq = a.find('=');
    if (eq == std::string::npos) throw usage_error("--initial takes OBJECT=STATE, got \"" + a + "\"");
    const victor::ObjectId o = s.object_index(a.substr(0, eq), "--initial");
    states[o] = s.state_index(o, a.substr(eq + 1), "--initial " + a.substr(0, eq));
  }
  return states;
}

std::string read_input(const std::string& path) {
  std::ostringstream text;
  if (path == "-") {
    text << std::cin.rdbuf();
  } else {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw victor::io_error("cannot open \"" + path + "\"");
    text << in.rdbuf();
  }
  return text.str();
}

// Scores an oracle-annotated episode of the task and prints stage, motion and potential per step.
void demo(const victor::TaskKnowledge& k) {
  const victor::Schema& s = *k.schema;
  std::cout << "task: " << k.instruction << "\n" << victor::write_knowledge(k) << "\n";
  const victor::OracleVictor model;
  auto episode = model.begin(k);
  const auto frames = victor::examples::oracle_episode(k);
  const auto obs = victor::examples::observations(frames);
  std::printf("%4s  %-6s %-48s %8s %9s %8s\n", "t", "stage", "motion", "progress", "potential", "reward");
  for (std::size_t t = 0; t < obs.size(); ++t) {
    const victor::StepInfo info = model.step(episode, obs[t]);
    const bool done = info.stage >= victor::StageIndex(k.stage_count());
    const std::string motion = done ? "(goal reached)" : s.motions[k.stages[info.stage].motions[info.motion]];
    std::printf("%4zu  %-6d %-48s %8.2f %9.2f %8.2f\n", t, info.stage, motion.c_str(), info.progress, info.potential,
                info.reward);
  }
}

int run(const Arguments& a) {
  const auto schema = victor::schemas::by_name(a.schema);
  if (a.command == "validate") {
    if (a.positional.size() != 1) throw usage_error("validate takes one FILE (or - for standard input)");
    std::cout << victor::write_knowledge(victor::read_knowledge(read_input(a.positional[0]), schema));
    return 0;
  }
  if (a.command != "decompose" && a.command != "prompt" && a.command != "demo")
    throw usage_error("unknown command \"" + a.command + "\"");
  const bool demo_default = a.command == "demo" && a.positional.empty();
  if (!demo_default && a.positional.size() != 1) throw usage_error(a.command + " takes one instruction");
  const std::string instruction =
      demo_default ? "open the drawer then move the blue block to the drawer" : a.positional[0];
  const auto initial = initial_states(*schema, a.initial);
  if (a.command == "prompt") {
    std::cout << victor::build_prompt(*schema, instruction, initial);
    return 0;
  }
  const auto knowledge = victor::decompose(schema, instruction, initial);
  if (a.command == "demo") demo(knowledge);
  else std::cout << victor::write_knowledge(knowledge);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const usage_error& e) {
    std::cerr << "victor-task: " << e.what() << "\n" << usage_text;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "victor-task: " << e.what() << "\n";
    return 1;
  }
}
