// The options that `experiment` and `demo` share: the PPO/experiment settings and the reward
// models' data and training budget, read from a victor-toyworld command line.
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "args.hpp"
#include "experiment.hpp"

namespace victor::rl {

struct ExperimentOptions {
  ExperimentSettings experiment;
  ZooSettings zoo;
};

// The shared options and switches that experiment_options reads, and their usage. A command parses its own
// options joined with these (shared_options), so that none can be missing from one command's list. The number of
// task videos (--per-task) is experiment's own: demo trains no reward on task videos, so it refuses the option.
inline constexpr std::array<std::string_view, 35> shared_option_names = {
    "--steps-scale",       "--threads",           "--envs",               "--eval-episodes", "--escape-episodes",
    "--expert-demonstrations",
    "--ppo-lr",            "--ppo-entropy",       "--ppo-entropy-final",  "--ppo-epochs",    "--ppo-rollout",
    "--ppo-minibatch",     "--ppo-gae-lambda",    "--ppo-obs-norm",       "--per-motion",    "--handover-starts",
    "--decoys",            "--reward-steps",
    "--mpe-candidates",    "--mpe-score",         "--shaping-gamma",     "--progress-contrast", "--calibrated-progress",
    "--calibrated-motions", "--advance-progress", "--lapse-progress", "--frame-size", "--views", "--context-lag",
    "--anchor", "--progress-ema", "--lambda-m", "--success-bonus", "--neighbour-negatives", "--seed"};
inline constexpr std::array<std::string_view, 9> shared_switch_names = {
    "--mpe-ensemble", "--in-order-motions", "--motion-context-only", "--anchor-to-go", "--anchor-elapsed",
    "--held-progress", "--skip-start-frame", "--keypoints", "--held-out-range"};
inline constexpr std::string_view shared_options_usage =
    "[--steps-scale X] [--threads N] [--envs N] [--eval-episodes N] [--escape-episodes N] "
    "[--expert-demonstrations N] [--ppo-lr X] "
    "[--ppo-entropy X [--ppo-entropy-final X]] [--ppo-epochs N] [--ppo-rollout N] [--ppo-minibatch N] "
    "[--ppo-obs-norm 0|1] [--ppo-gae-lambda X] [--success-bonus B] "
    "[--per-motion N] [--handover-starts Q] [--skip-start-frame] [--decoys N] [--reward-steps N] "
    "[--mpe-candidates K [--mpe-score concordance|falls] [--mpe-ensemble]] [--shaping-gamma G] "
    "[--progress-contrast W] [--neighbour-negatives Q] "
    "[--anchor W [--anchor-to-go | --anchor-elapsed]] "
    "[--lambda-m L] [--calibrated-progress E [--calibrated-motions \"MOTION,...\"]] "
    "[--in-order-motions [--advance-progress P [--lapse-progress L]]] [--held-out-range] "
    "[--frame-size N] [--views 1|2] [--keypoints] "
    "[--context-lag K [--motion-context-only]] [--progress-ema A | --held-progress] [--seed S]";

// The command line as a shell would take it back ("victor-toyworld experiment --tasks \"open the box\" ..."), for
// the record that a run's outputs keep.
inline std::string command_line(const std::string& command, const std::vector<std::string>& argv) {
  std::string line = "victor-toyworld " + command;
  for (const auto& s : argv) line += " " + (s.find(' ') != std::string::npos ? "\"" + s + "\"" : s);
  return line;
}

// Parses a command line of the command's `own` options and the shared ones.
inline toyworld::cli::Args shared_options(const std::vector<std::string>& argv, std::vector<std::string_view> own) {
  own.insert(own.end(), shared_option_names.begin(), shared_option_names.end());
  return toyworld::cli::Args(argv, own, {shared_switch_names.begin(), shared_switch_names.end()});
}

inline ExperimentOptions experiment_options(const toyworld::cli::Args& a) {
  ExperimentOptions o;
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  o.experiment.steps_scale = a.number("--steps-scale", o.experiment.steps_scale, 1e-4, 100.0);  // Table 8's budgets
  o.experiment.threads = a.number("--threads", cores, 1, 256);
  o.experiment.envs = a.number("--envs", o.experiment.envs, std::size_t(1), std::size_t(1024));
  o.experiment.eval_episodes = a.number("--eval-episodes", o.experiment.eval_episodes, 1, 100000);
  o.experiment.escape_episodes = a.number("--escape-episodes", o.experiment.escape_episodes, 0, 100000);
  o.experiment.expert_demonstrations =
      a.number("--expert-demonstrations", o.experiment.expert_demonstrations, 0, 100000);
  auto& ppo = o.experiment.ppo;  // Table 12 fixes only the learning rate, gamma and reward normalisation
  ppo.lr = a.number("--ppo-lr", ppo.lr, 1e-7, 1.0);
  ppo.entropy = a.number("--ppo-entropy", ppo.entropy, 0.0, 10.0);
  if (a.get("--ppo-entropy-final")) ppo.entropy_final = a.number("--ppo-entropy-final", 0.0, 0.0, 10.0);
  ppo.epochs = a.number("--ppo-epochs", ppo.epochs, 1, 1000);
  ppo.steps_per_env = a.number("--ppo-rollout", ppo.steps_per_env, 1, 100000);
  ppo.minibatch = a.number("--ppo-minibatch", ppo.minibatch, 1, 1000000);
  ppo.gae_lambda = a.number("--ppo-gae-lambda", ppo.gae_lambda, 0.0, 1.0);
  ppo.normalise_observations = a.number("--ppo-obs-norm", int(ppo.normalise_observations), 0, 1) == 1;
  o.experiment.success_bonus = float(a.number("--success-bonus", double(o.experiment.success_bonus), 0.0, 1e6));
  o.zoo.per_motion = a.number("--per-motion", o.zoo.per_motion, 3, 10000);
  o.zoo.handover_starts = a.number("--handover-starts", o.zoo.handover_starts, 0.0, 1.0);
  o.zoo.skip_start_frame = a.flag("--skip-start-frame");
  o.zoo.decoys = a.number("--decoys", o.zoo.decoys, 0, 10000);
  const long steps = a.number<long>("--reward-steps", o.zoo.mpe.train.steps, 1, 10000000);
  o.zoo.mpe.train.steps = o.zoo.liv.steps = o.zoo.lorel.steps = steps;
  o.zoo.mpe.candidates = a.number("--mpe-candidates", o.zoo.mpe.candidates, 1, 64);
  o.zoo.mpe.ensemble = a.flag("--mpe-ensemble");
  if (const auto score = a.get("--mpe-score")) {
    if (*score != "concordance" && *score != "falls")
      throw toyworld::cli::usage_error("--mpe-score expects concordance or falls, got \"" + *score + "\"");
    if (o.zoo.mpe.candidates < 2 || o.zoo.mpe.ensemble)
      throw toyworld::cli::usage_error("--mpe-score chooses among --mpe-candidates K (K >= 2) and is not for "
                                       "--mpe-ensemble, which keeps them all");
    o.zoo.mpe.candidate_score = *score == "falls" ? CandidateScore::falls : CandidateScore::concordance;
  }
  o.zoo.shaping_gamma = float(a.number("--shaping-gamma", double(o.zoo.shaping_gamma), 0.5, 1.0));
  auto& weights = o.zoo.mpe.train.weights;
  weights.progress_contrast = a.number("--progress-contrast", weights.progress_contrast, 0.0, 1000.0);
  o.zoo.mpe.train.neighbour_negatives =
      a.number("--neighbour-negatives", o.zoo.mpe.train.neighbour_negatives, 0.0, 1.0);
  toyworld::cli::anchor_options(a, o.zoo.mpe.train);  // default: L_anchor to go at weight 4 (victor_training)
  auto& mpe = o.zoo.mpe;
  mpe.lambda_m = float(a.number("--lambda-m", double(mpe.lambda_m), 0.0, 1000.0));
  mpe.calibrated_progress = float(a.number("--calibrated-progress", double(mpe.calibrated_progress), 0.0, 1.0));
  if (const auto motions = a.get("--calibrated-motions")) {
    if (mpe.calibrated_progress == 0)
      throw toyworld::cli::usage_error("--calibrated-motions needs --calibrated-progress E with E > 0");
    const auto schema = schemas::paper_sim();
    for (const auto& name : toyworld::cli::split_list(*motions))  // an unknown name: exit 1, naming the motions
      mpe.calibrated_motions.push_back(schema->motion_index(name, "--calibrated-motions"));
    if (mpe.calibrated_motions.empty()) throw toyworld::cli::usage_error("--calibrated-motions needs a motion");
  }
  mpe.selection.in_order = a.flag("--in-order-motions");
  mpe.advance_progress = toyworld::cli::advance_progress_option(a, mpe.selection.in_order);
  mpe.lapse_progress = toyworld::cli::lapse_progress_option(a, mpe.advance_progress);
  mpe.held_out_range = a.flag("--held-out-range");
  if (mpe.held_out_range && mpe.advance_progress == 0 && mpe.calibrated_progress == 0)
    throw toyworld::cli::usage_error("--held-out-range needs --advance-progress P or --calibrated-progress E, "
                                     "which read the range");
  mpe.progress_memory.ema = float(a.number("--progress-ema", 0.0, 0.0, 0.99));
  mpe.progress_memory.held = a.flag("--held-progress");
  if (mpe.progress_memory.held && mpe.progress_memory.ema != 0)
    throw toyworld::cli::usage_error("--progress-ema and --held-progress are two memories of progress; give one");
  toyworld::cli::motion_context_options(a, mpe.heads);  // default: the single frame (single_frame_heads)
  // The videos and the environments' frames are rendered at N x N, each stacking --views camera views; the zoo
  // has the MPE read them whole.
  o.zoo.frame = a.number("--frame-size", o.zoo.frame, toyworld::smallest_mpe_frame, toyworld::largest_mpe_frame);
  o.zoo.views = a.number("--views", o.zoo.views, 1, toyworld::Renderer::max_views);
  o.zoo.mpe.encoder.keypoints = a.flag("--keypoints");  // the MPE's encoder also reads a spatial softmax
  const auto seed = a.number<std::uint64_t>("--seed", 0, 0, UINT64_MAX);
  o.zoo.seed = o.zoo.mpe.train.seed = o.zoo.liv.seed = o.zoo.lorel.seed = seed;
  o.zoo.threads = o.experiment.threads;
  return o;
}

}  // namespace victor::rl
