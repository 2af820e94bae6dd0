// victor-toyworld experiment: PPO with each named reward on each task and seed (§5.2–5.3), writing
// results.json, the paper's Tables 1–3 as markdown, learning curves and potential-curve figures, and the MPE
// `victor` read, which eval-reward measures.
#include <Eigen/Core>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "experiment_options.hpp"
#include "report.hpp"

namespace {

using namespace victor;

int run(const std::vector<std::string>& argv) {
  namespace tw = victor::toyworld;
  const tw::cli::Args a =
      rl::shared_options(argv, {"--tasks", "--rewards", "--seeds", "--first-seed", "--out", "--per-task"});
  const std::string task_list = a.required("--tasks"), out = a.required("--out");
  const std::vector<std::string> rewards = tw::cli::split_list(a.required("--rewards"));
  const int seeds = a.number("--seeds", 3, 1, 100), first_seed = a.number("--first-seed", 0, 0, 1000000);
  std::vector<int> tasks;
  if (task_list == "all")
    for (int t = 0; t < tw::task_count; ++t) tasks.push_back(t);
  else  // an unknown name: exit 1, naming the tasks
    for (const auto& name : tw::cli::split_list(task_list)) tasks.push_back(tw::task_index(name));
  if (tasks.empty() || rewards.empty()) throw tw::cli::usage_error("--tasks and --rewards need at least one name");
  rl::check_reward_names(rewards);  // an unknown name: exit 1 before anything is written
  rl::ExperimentOptions options = rl::experiment_options(a);
  options.zoo.per_task = a.number("--per-task", options.zoo.per_task, 3, 10000);
  Eigen::setNbThreads(1);  // parallelism is over runs, one per core

  const auto start = std::chrono::steady_clock::now();
  std::filesystem::create_directories(out);
  std::fprintf(stderr, "experiment: %zu tasks x %zu rewards x %d seeds (from %d) on %d threads, steps scale %g\n",
               tasks.size(), rewards.size(), seeds, first_seed, options.experiment.threads,
               options.experiment.steps_scale);
  const rl::RewardZoo zoo(options.zoo, rewards, &std::cerr);
  const std::string command = rl::command_line("experiment", argv);
  const std::filesystem::path dir(out);
  const auto mpes = zoo.save_victor_mpes(dir, {{"command", command}, {"video_set", options.zoo.seed}});
  const auto runs = rl::run_experiment(tasks, rewards, first_seed, seeds, zoo, options.experiment, stderr);
  rl::Outcomes results = rl::outcomes(runs);
  if (options.experiment.expert_demonstrations > 0) {
    std::fprintf(stderr, "probing the rewards along %d expert demonstrations per task ...\n",
                 options.experiment.expert_demonstrations);
    results.experts = rl::probe_rewards_on_experts(tasks, rewards, zoo, options.experiment);
  }

  rl::write_results_json(dir / "results.json", results);
  rl::write_tables_markdown(dir / "tables.md", results, command, options.experiment.escape_episodes,
                            options.experiment.expert_demonstrations);
  rl::write_learning_curves(dir / "learning_curves.png", runs, tasks, rewards);
  std::fprintf(stderr, "writing potential-curve figures ...\n");
  rl::write_potential_figures(dir, zoo, rewards);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s/{results.json,tables.md,learning_curves.png,potential_*.png%s} in %.0f s\n", out.c_str(),
              mpes.empty() ? "" : mpes.size() > 1 ? ",victor_mpe_*.safetensors" : ",victor_mpe.safetensors", seconds);
  return 0;
}

const std::string usage =
    "--tasks all|\"TASK,TASK,...\" --rewards \"NAME,...\" --seeds K --out DIR [--first-seed S] [--per-task N] " +
    std::string(rl::shared_options_usage);

}  // namespace

VICTOR_TOYWORLD_COMMAND(experiment,
                        {"experiment", "PPO with the named rewards on the tasks (Tables 1-3, learning and potential curves)",
                         usage, run});
