// The non-neural cost of a reward step (state copy, stage matching, potential, shaping) for 1 and
// 256 environments, and the offline decomposer's latency. Throughput is environment-steps/s.
#include <benchmark/benchmark.h>

#include <victor/victor.hpp>

#include "common/oracle_episode.hpp"

namespace {

constexpr const char* long_task = "open the box then open the light then open the drawer then reach the blue block";

template <class Model>
void reward_step(benchmark::State& state) {
  const Model model;
  const auto k = victor::decompose(victor::schemas::paper_sim(), long_task);
  const auto frames = victor::examples::oracle_episode(k, 8);
  const auto obs = victor::examples::observations(frames);
  const std::size_t n = std::size_t(state.range(0));
  auto batch = model.begin_batch(model.prepare(k), n);
  std::vector<victor::Observation> step_obs(n);
  std::vector<victor::StepInfo> out(n);
  std::size_t t = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) step_obs[i] = obs[(t + i) % obs.size()];
    model.step(batch, step_obs, out);
    benchmark::DoNotOptimize(out.data());
    ++t;
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
}

void decompose(benchmark::State& state) {
  const auto schema = victor::schemas::paper_sim();
  for (auto _ : state) benchmark::DoNotOptimize(victor::decompose(schema, "Please turn on the lamp, then pull out the drawer and finally reach the cube."));
}

}  // namespace

BENCHMARK_TEMPLATE(reward_step, victor::OracleVictor)->Name("reward_step/exact")->Arg(1)->Arg(256);
BENCHMARK_TEMPLATE(reward_step, victor::RewardModel<victor::GroundTruthStates, victor::RobustMatch>)
    ->Name("reward_step/robust")->Arg(1)->Arg(256);
BENCHMARK_TEMPLATE(reward_step, victor::Normalized<victor::WithSuccessBonus<victor::OracleVictor>>)
    ->Name("reward_step/normalized_bonus")->Arg(1)->Arg(256);
BENCHMARK(decompose);
