// The policy-learning experiment of §5.2–5.3: PPO on every (task, reward, seed) with each task's
// Table 8 budget, runs spread over all cores; success rates, learning curves and the tables.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "escape_probe.hpp"
#include "rewards/oracle_watch.hpp"
#include "rewards/zoo.hpp"
#include "task_env.hpp"

namespace victor::rl {

// Table 8's "Max Training Step" of each task, in toyworld::task_names order.
inline long table8_budget(int task) {
  static constexpr long budget[tw::task_count] = {30000,  100000, 300000, 50000,  50000, 200000,
                                                  200000, 400000, 400000, 400000, 500000};
  tw::task(task);  // validates the index
  return budget[task];
}

struct ExperimentSettings {
  double steps_scale = 1.0;
  // Environments stepped together; each PPO update takes envs * PpoConfig::steps_per_env steps, so fewer
  // environments update the policy more often within a Table 8 budget. 8 rather than 16 (3 PPO seeds): victor's
  // summed mean success over the 11 tasks rose from 3.16 to 4.28 on video set 0 (reach, pick, move, the box and
  // the drawer at 0.95-1.00 on 2-3 seeds each) and from 1.74 to 2.02 on video set 4 (reach 0.49 to 0.97, pick
  // 0.29 to 0.07), victor-oracle's from 9.92 to 10.33. With 4 the drawer failed on every seed of set 0 (issue 5's
  // notes).
  std::size_t envs = 8;
  int eval_episodes = 100;
  // PpoConfig's defaults but an entropy bonus of 0.03 rather than 0.01 (3 PPO seeds): victor's summed mean success
  // over the 11 tasks rose from 4.28 to 4.64 on video set 0 and from 2.02 to 2.90 on set 4, and 5 of the 36
  // multi-stage runs succeeded (drawer -> light, box -> pick, box -> light -> pick, the 4-stage task twice)
  // where none had; victor-oracle's from 10.33 to 10.45 (issue 5's notes). Held for the whole run: falling
  // linearly from 0.05 to 0.01 (--ppo-entropy-final) gave 3.47 on set 0.
  PpoConfig ppo{.entropy = 0.03};
  int threads = 2;
  // The sparse success reward PPO is paid on top of the shaped reward when an episode succeeds (§5.2;
  // TaskEnvConfig::success_bonus). 1, though victor's potential rises by 36 per motion: at 36 the 11-task sum (3 PPO
  // seeds, video set 0) was 4.79 against 5.42. The seeds that fail never reach the goal in training, so no bonus
  // reaches them; and seed 0 of "reach the blue block", 1.00 at a bonus of 1, ended two thirds along (issue 5's notes).
  float success_bonus = TaskEnvConfig{}.success_bonus;
  // Failed evaluation episodes of each run whose last worlds are probed (escape_probe.hpp); 0: none.
  int escape_episodes = 16;
  // Expert demonstrations of each task along which each reward is probed (probe_experts); 0: none.
  int expert_demonstrations = 16;
};

struct RunResult {
  int task = 0;
  std::string reward;
  int seed = 0;
  double success = 0;                   // evaluation success rate of the sampled policy
  // The same episodes' success when the policy takes its most likely action (SB3's evaluate_policy default). The
  // sampled policy is the one reported: on video set 0 (3 PPO seeds) victor's 11-task sum was 5.42 sampled and 4.11
  // greedy (reach 1.00 and 0.90, the 4-stage task 0.86 and 0.32), so the policies lean on their sampling to get on
  // from where their reward misleads them (issue 5's notes).
  double greedy_success = 0;
  // The mean over the evaluation episodes of the potential of their last observation, scaled as RewardFunction says:
  // by the reward's own reading, and by victor-oracle's (OracleWatch). The first well above the second: the
  // policy learned to settle where the reward overrates the state.
  double end_potential = 0, end_oracle_potential = 0;
  EscapeProbe escape;  // from where failed evaluation episodes end, does the reward lead on to the goal?
  std::vector<long> curve_steps;        // after each PPO update
  std::vector<double> curve_success;    // success rate of the training episodes of that update
  long steps = 0;
  double seconds = 0;
};

// One PPO run: train on the task with the reward, then evaluate the sampled policy on
// `eval_episodes` fresh episodes (success judged by the task's own predicate), reading where they end by
// the reward and by the oracle, and the greedy policy on the same first worlds.
inline RunResult run_policy_learning(int task, const std::string& reward, int seed, const RewardZoo& zoo,
                                     const ExperimentSettings& s,
                                     const std::function<void(const PpoProgress&, long budget)>& on_update = {}) {
  const auto start = std::chrono::steady_clock::now();
  RunResult r{task, reward, seed};
  TaskEnvConfig env_config{.task = task, .envs = s.envs, .success_bonus = s.success_bonus,
                           .frame = zoo.frame(), .seed = std::uint64_t(seed) * 1000003 + std::uint64_t(task)};
  TaskEnv env(env_config, zoo.make(reward, task));
  Ppo ppo(s.ppo, env.obs_dim(), env.actions(), std::uint64_t(seed) * 7777 + 1);
  const long budget = std::max<long>(long(s.ppo.steps_per_env) * long(s.envs),
                                     std::lround(double(table8_budget(task)) * s.steps_scale));
  ppo.train(env, budget, [&](const PpoProgress& p) {
    r.curve_steps.push_back(p.env_steps);
    r.curve_success.push_back(p.success_rate);
    if (on_update) on_update(p, budget);
  });
  r.steps = r.curve_steps.empty() ? 0 : r.curve_steps.back();
  TaskEnvConfig eval_config = env_config;
  eval_config.envs = std::size_t(s.eval_episodes);
  eval_config.seed = env_config.seed + 0x5EED;
  eval_config.keep_episodes = s.escape_episodes > 0;
  auto watch = std::make_shared<OracleWatch>(zoo.make(reward, task), zoo.make("victor-oracle", task));
  TaskEnv eval(eval_config, watch);
  std::vector<std::vector<tw::World>> failed;
  r.success = ppo.evaluate(eval, false, [&](std::size_t i) {
    r.end_potential += double(eval.potentials()[i]) / double(eval.size());
    r.end_oracle_potential += double(watch->oracle_potentials()[i]) / double(eval.size());
    const auto& episode = eval.last_episode(i);
    if (int(failed.size()) < s.escape_episodes && !tw::task_success(task, episode.back())) failed.push_back(episode);
  });
  TaskEnvConfig greedy_config = eval_config;  // the same first worlds
  greedy_config.keep_episodes = false;
  TaskEnv greedy_eval(greedy_config, zoo.make(reward, task));
  r.greedy_success = ppo.evaluate(greedy_eval, true);
  if (!failed.empty())
    r.escape = probe_escape(task, failed, *zoo.make(reward, task), *zoo.make("victor-oracle", task), zoo.frame(),
                            eval_config.seed + 0xE5CA);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

struct Summary {
  double mean = 0, std = 0;
  std::vector<double> per_seed;
  std::vector<int> seeds;  // the PPO seed of each of per_seed, when the runs name theirs
};

inline Summary summarise(const std::vector<double>& xs) {
  Summary s{0, 0, xs};
  for (double x : xs) s.mean += x / double(xs.size());
  for (double x : xs) s.std += (x - s.mean) * (x - s.mean) / double(xs.size());
  s.std = std::sqrt(s.std);
  return s;
}

// Runs every (task, reward, seed) on `threads` threads, printing a line per finished run. The PPO seeds are
// first_seed .. first_seed + seeds - 1; a run depends on its own seed only, so a row can be extended by more seeds
// without re-running the ones it has.
inline std::vector<RunResult> run_experiment(const std::vector<int>& tasks, const std::vector<std::string>& rewards,
                                             int first_seed, int seeds, const RewardZoo& zoo,
                                             const ExperimentSettings& s, std::FILE* log) {
  struct Job {
    int task, seed;
    std::string reward;
    double cost;
  };
  std::vector<Job> jobs;
  for (int t : tasks)
    for (const auto& r : rewards)
      for (int k = first_seed; k < first_seed + seeds; ++k) jobs.push_back({t, k, r, double(table8_budget(t))});
  // Longest first keeps both cores busy until the end.
  std::stable_sort(jobs.begin(), jobs.end(), [](const Job& a, const Job& b) { return a.cost > b.cost; });
  double total_cost = 0;
  for (const auto& j : jobs) total_cost += j.cost;
  std::vector<RunResult> results(jobs.size());
  std::mutex mutex;
  std::size_t done = 0;
  double done_cost = 0;
  const auto start = std::chrono::steady_clock::now();
  RewardZoo::run_parallel(jobs.size(), s.threads, [&](std::size_t i) {
    const Job& j = jobs[i];
    results[i] = run_policy_learning(j.task, j.reward, j.seed, zoo, s);
    const std::lock_guard lock(mutex);
    ++done;
    done_cost += j.cost;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = elapsed * (total_cost - done_cost) / done_cost;
    if (log)
      std::fprintf(log, "[%zu/%zu] %-22s seed %d  %s: success %.2f  (%ld steps, %.0f s, %.0f steps/s)  elapsed %.0f s, ETA %.0f s\n",
                   done, jobs.size(), j.reward.c_str(), j.seed, std::string(tw::task_names[std::size_t(j.task)]).c_str(),
                   results[i].success, results[i].steps, results[i].seconds, double(results[i].steps) / results[i].seconds,
                   elapsed, eta),
          std::fflush(log);
  });
  return results;
}

// probe_experts of `reward` along ExperimentSettings::expert_demonstrations of `task`, the same demonstrations for
// every reward. One probe per reward model: it involves no policy, so no PPO seed.
inline EscapeProbe probe_on_experts(int task, const std::string& reward, const RewardZoo& zoo,
                                    const ExperimentSettings& s) {
  return probe_experts(task, s.expert_demonstrations, *zoo.make(reward, task), *zoo.make("victor-oracle", task),
                       zoo.frame(), 0xD3E0 + std::uint64_t(task));
}

// probe_on_experts of every task with every reward, on `threads` threads.
inline std::map<int, std::map<std::string, EscapeProbe>> probe_rewards_on_experts(
    const std::vector<int>& tasks, const std::vector<std::string>& rewards, const RewardZoo& zoo,
    const ExperimentSettings& s) {
  std::vector<std::pair<int, std::string>> jobs;
  for (int t : tasks)
    for (const auto& r : rewards) jobs.emplace_back(t, r);
  std::vector<EscapeProbe> probes(jobs.size());
  RewardZoo::run_parallel(jobs.size(), s.threads, [&](std::size_t i) {
    probes[i] = probe_on_experts(jobs[i].first, jobs[i].second, zoo, s);
  });
  std::map<int, std::map<std::string, EscapeProbe>> out;
  for (std::size_t i = 0; i < jobs.size(); ++i) out[jobs[i].first][jobs[i].second] = probes[i];
  return out;
}

// results[task][reward]: one outcome of the runs (their success rate unless told) over seeds.
inline std::map<int, std::map<std::string, Summary>> summarise(const std::vector<RunResult>& runs,
                                                               double RunResult::*outcome = &RunResult::success) {
  std::map<int, std::map<std::string, std::vector<std::pair<int, double>>>> by;
  for (const auto& r : runs) by[r.task][r.reward].push_back({r.seed, r.*outcome});
  std::map<int, std::map<std::string, Summary>> out;
  for (auto& [t, rewards] : by)
    for (auto& [name, xs] : rewards) {
      std::sort(xs.begin(), xs.end());
      std::vector<double> v;
      for (const auto& x : xs) v.push_back(x.second);
      Summary& s = out[t][name] = summarise(v);
      for (const auto& x : xs) s.seeds.push_back(x.first);
    }
  return out;
}

}  // namespace victor::rl
