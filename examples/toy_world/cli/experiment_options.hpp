// The options that `experiment` and `demo` share: the PPO/experiment settings and the reward
// models' data and training budget, read from a victor-toyworld command line.
#pragma once

#include <algorithm>
#include <thread>

#include "args.hpp"
#include "experiment.hpp"

namespace victor::rl {

struct ExperimentOptions {
  ExperimentSettings experiment;
  ZooSettings zoo;
};

// The shared options, which a command must accept: --steps-scale --threads --envs --eval-episodes
// --per-motion --per-task --reward-steps --mpe-candidates --shaping-gamma --seed, and the switch --mpe-ensemble.
inline ExperimentOptions experiment_options(const toyworld::cli::Args& a) {
  ExperimentOptions o;
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  o.experiment.steps_scale = a.number("--steps-scale", 1.0, 1e-4, 100.0);  // Table 8's budgets
  o.experiment.threads = a.number("--threads", cores, 1, 256);
  o.experiment.envs = std::size_t(a.number("--envs", 16, 1, 1024));
  o.experiment.eval_episodes = a.number("--eval-episodes", 100, 1, 100000);
  o.zoo.per_motion = a.number("--per-motion", o.zoo.per_motion, 3, 10000);
  o.zoo.per_task = a.number("--per-task", o.zoo.per_task, 3, 10000);
  const long steps = a.number<long>("--reward-steps", o.zoo.mpe.train.steps, 1, 10000000);
  o.zoo.mpe.train.steps = o.zoo.liv.steps = o.zoo.lorel.steps = steps;
  o.zoo.mpe.candidates = a.number("--mpe-candidates", o.zoo.mpe.candidates, 1, 64);
  o.zoo.mpe.ensemble = a.flag("--mpe-ensemble");
  o.zoo.shaping_gamma = float(a.number("--shaping-gamma", double(o.zoo.shaping_gamma), 0.5, 1.0));
  const auto seed = a.number<std::uint64_t>("--seed", 0, 0, UINT64_MAX);
  o.zoo.seed = o.zoo.mpe.train.seed = o.zoo.liv.seed = o.zoo.lorel.seed = seed;
  o.zoo.threads = o.experiment.threads;
  return o;
}

}  // namespace victor::rl
