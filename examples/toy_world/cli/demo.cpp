// victor-toyworld demo, the README's main demo: make the motion-level videos, train the reward model
// on them, train PPO on "open the drawer then move the blue block to the drawer" once with the
// `victor` reward, once with `sparse` and once with `victor-oracle` (the ceiling: a perfect Motion
// Progress Evaluator), print the three success rates, where the victor reward falls in the way of its failed
// episodes and of expert demonstrations (escape_probe.hpp), and write the potential curves and the MPE.
#include <Eigen/Core>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "args.hpp"
#include "commands.hpp"
#include "experiment_options.hpp"
#include "report.hpp"

namespace {

using namespace victor;

int run(const std::vector<std::string>& argv) {
  namespace tw = victor::toyworld;
  const tw::cli::Args a = rl::shared_options(argv, {"--out"});
  const std::filesystem::path out = a.get("--out").value_or("victor-demo");
  const rl::ExperimentOptions options = rl::experiment_options(a);
  Eigen::setNbThreads(1);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  std::filesystem::create_directories(out);

  const int task = tw::task_index("open the drawer then move the blue block to the drawer");
  std::fprintf(stderr, "[1/4] task: \"%s\"\n", std::string(tw::task_names[std::size_t(task)]).c_str());
  std::fprintf(stderr, "[2/4] motion-level videos and the VICtoR reward model (trained on motion videos only)\n");
  const rl::RewardZoo zoo(options.zoo, {"victor"}, &std::cerr);
  const auto mpes =
      zoo.save_victor_mpes(out, {{"command", rl::command_line("demo", argv)}, {"video_set", options.zoo.seed}});
  std::fprintf(stderr, "      done at %.0f s\n", elapsed());

  std::fprintf(stderr, "[3/4] PPO with the victor, sparse and victor-oracle rewards, in parallel (%ld steps each)\n",
               std::lround(double(rl::table8_budget(task)) * options.experiment.steps_scale));
  const std::vector<std::string> rewards = {"victor", "sparse", "victor-oracle"};
  std::vector<rl::RunResult> runs(rewards.size());
  std::mutex mutex;
  rl::RewardZoo::run_parallel(rewards.size(), options.experiment.threads, [&](std::size_t i) {
    long next_report = 0;
    runs[i] = rl::run_policy_learning(task, rewards[i], int(options.zoo.seed), zoo, options.experiment,
                                      [&](const rl::PpoProgress& p, long budget) {
                                        if (p.env_steps < next_report) return;
                                        next_report += budget / 10;
                                        const std::lock_guard lock(mutex);
                                        std::fprintf(stderr, "      %-13s %7ld / %ld steps  training success %.2f  (%.0f s)\n",
                                                     rewards[i].c_str(), p.env_steps, budget, p.success_rate, elapsed());
                                      });
  });

  std::fprintf(stderr, "[4/4] potential curves\n");
  rl::plot::Figure f{"VICtoR potential: \"" + std::string(tw::task_names[std::size_t(task)]) + "\"", {}, 2};
  const std::vector<std::string> curves = {"victor", "stage", "victor-oracle"};
  f.charts.push_back(rl::potential_chart("expert video", tw::run_task(task, 2024).frames, task, zoo, curves));
  tw::World start_world;
  start_world.reset(tw::task(task).initial, 2024);
  const std::vector<tw::Motion> misordered = {tw::Motion::reach_block, tw::Motion::lift_block};
  f.charts.push_back(rl::potential_chart("misordered video (pick the block first)",
                                         tw::run_motions(start_world, misordered, 2024).frames, task, zoo, curves));
  rl::plot::write_figure_png((out / "potential.png").string(), f);
  rl::write_learning_curves(out / "learning_curves.png", runs, {task}, rewards);

  // The sampled policy's, as experiment reports; greedy beside it (RunResult::greedy_success).
  for (std::size_t i = 0; i < rewards.size(); ++i)
    std::printf("success rate with %s%s: %.2f (greedy %.2f)\n", rewards[i].c_str(),
                rewards[i] == "victor-oracle" ? " (the ceiling of a perfect MPE)" : "", runs[i].success,
                runs[i].greedy_success);
  std::printf("victor's evaluation episodes end at potential %.2f by the victor reward and %.2f by the oracle (1 = done)\n",
              runs[0].end_potential, runs[0].end_oracle_potential);
  const rl::EscapeProbe& probe = runs[0].escape;
  if (const auto at = rl::most_walled(probe)) {
    const rl::MotionRise& m = probe.motions[std::size_t(*at)];
    std::printf("from where %d of its failed episodes stop, the experts' way on to the goal meets a fall of the victor "
                "reward in %d, most at \"%s\" (%d, %.2f deep on average)\n",
                probe.continued, rl::wall_count(probe), std::string(tw::description(*at)).c_str(), m.walls,
                m.wall_height / m.walls);
  }
  if (options.experiment.expert_demonstrations > 0) {
    const int n = options.experiment.expert_demonstrations;
    const rl::EscapeProbe experts = rl::probe_on_experts(task, "victor", zoo, options.experiment);
    if (const auto at = rl::most_walled(experts)) {
      const rl::MotionRise& m = experts.motions[std::size_t(*at)];
      std::printf("along %d expert demonstrations of the task from its start, the victor potential falls by more than "
                  "%.2f below its best so far in %d, most at \"%s\" (%d, %.2f deep on average)\n",
                  n, rl::escape_wall, rl::wall_count(experts), std::string(tw::description(*at)).c_str(), m.walls,
                  m.wall_height / m.walls);
    } else {
      std::printf("along %d expert demonstrations of the task from its start, the victor potential never falls by "
                  "more than %.2f below its best so far\n", n, rl::escape_wall);
    }
  }
  std::printf("figures: %s, %s; the reward's MPE: %s (%.0f s in all)\n", (out / "potential.png").string().c_str(),
              (out / "learning_curves.png").string().c_str(), mpes.front().string().c_str(), elapsed());
  return 0;
}

const std::string usage = "[--out DIR] " + std::string(rl::shared_options_usage);

}  // namespace

VICTOR_TOYWORLD_COMMAND(demo, {"demo", "the main demo: train the reward model, then PPO with victor, sparse and victor-oracle",
                               usage, run});
