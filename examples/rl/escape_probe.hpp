// Where a policy stops short of the goal, does its reward lead on from there? Failed runs of `victor` end where
// the learned and the oracle potential agree (issue 5's notes), so the level of the learned potential is right at
// those states and its slope towards the goal is in question. From the last world of failed evaluation episodes
// the task's experts carry on to the goal; along their steps, motion by motion, the reward's potential should rise
// as victor-oracle's does. Where it falls instead, the policy met a wall it had to cross against its reward. The
// same measure along the experts' way from the task's start (probe_experts) needs no policy at all.
#pragma once

#include <algorithm>
#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "experts.hpp"
#include "observation.hpp"
#include "replay.hpp"
#include "task_env.hpp"
#include "victor/knowledge/schema_json.hpp"

namespace victor::rl {

// The experts' way from `w` to the goal of `task`: the motions of its first unmet stage from the one the oracle
// places `w` in (toyworld::stage_motion_at), or that stage's first motion when that one cannot start there, then
// every motion of the later stages whose goals do not hold yet. nullopt when the experts cannot carry on (a block
// held part-lifted, say, is a start of no expert script) or do not reach the goal.
inline std::optional<tw::Rollout> expert_continuation(int task, const tw::World& w, std::uint64_t seed) {
  const auto first = tw::first_unmet_stage(task, w);
  if (!first) return std::nullopt;  // already done
  const auto& stages = tw::task(task).stages;
  const auto& here = stages[*first].motions;
  const tw::Motion at = tw::stage_motion_at(stages[*first].kind, w).first;
  auto from = std::find(here.begin(), here.end(), at);
  if (from == here.end() || !tw::can_start(at, w)) from = here.begin();
  std::vector<tw::Motion> motions(from, here.end());
  for (std::size_t s = *first + 1; s < stages.size(); ++s)
    if (!tw::stage_goal(stages[s].kind, w)) motions.insert(motions.end(), stages[s].motions.begin(), stages[s].motions.end());
  tw::Rollout r = tw::run_motions(w, motions, seed);
  if (!r.success || !tw::task_success(task, r.frames.back())) return std::nullopt;
  return r;
}

// A fall of the reward's potential by more than this below its best since the stop (the potential spans [0, 1]
// over the task) is a wall.
inline constexpr double escape_wall = 0.05;

// The change of the reward's and the oracle's potential over the experts' steps within one motion, and the walls
// whose foot lies in it.
struct MotionRise {
  long steps = 0;
  long against = 0;  // steps where the oracle's potential rose and the reward's fell
  double reward = 0, oracle = 0;
  // Continuations whose reward potential fell most, by more than escape_wall, at a step of this motion (a wall in
  // their way: the largest fall below its best since the stop), and those falls summed.
  int walls = 0;
  double wall_height = 0;
  // At those walls' tops (the step of the best the fall is measured from), the motion the reward read there
  // (RewardFunction::motion_read; nothing for a reward that reads none), and how many of those readings differ
  // from the motion the oracle places the world in.
  std::array<int, tw::motion_count> top_read{};
  int top_misread = 0;

  MotionRise& operator+=(const MotionRise& o) {
    steps += o.steps, against += o.against, reward += o.reward, oracle += o.oracle;
    walls += o.walls, wall_height += o.wall_height, top_misread += o.top_misread;
    for (std::size_t m = 0; m < top_read.size(); ++m) top_read[m] += o.top_read[m];
    return *this;
  }
};

struct EscapeProbe {
  int stopped = 0;    // failed evaluation episodes probed
  int continued = 0;  // of them, those from whose last world the experts reached the goal
  std::array<int, tw::motion_count> stops{};  // the motion the oracle places each probed last world in
  std::array<MotionRise, tw::motion_count> motions{};

  // A probed episode stopped in motion m or an expert stepped in it.
  bool touched(int m) const { return stops[std::size_t(m)] > 0 || motions[std::size_t(m)].steps > 0; }

  EscapeProbe& operator+=(const EscapeProbe& o) {
    stopped += o.stopped, continued += o.continued;
    for (std::size_t m = 0; m < stops.size(); ++m) stops[m] += o.stops[m], motions[m] += o.motions[m];
    return *this;
  }
};

// All the walls of a probe, and the motion where most of them stand (the first of a tie; nullopt without any).
inline int wall_count(const EscapeProbe& p) {
  int n = 0;
  for (const auto& m : p.motions) n += m.walls;
  return n;
}
inline std::optional<tw::Motion> most_walled(const EscapeProbe& p) {
  int best = 0;
  std::optional<tw::Motion> at;
  for (int m = 0; m < tw::motion_count; ++m)
    if (p.motions[std::size_t(m)].walls > best) best = p.motions[std::size_t(m)].walls, at = tw::Motion(m);
  return at;
}

namespace detail {

// probe_escape and probe_experts: each of `episodes` (at least two worlds each, so that its last world's potential
// is a step's) is replayed with its experts' continuation from its last world appended.
inline EscapeProbe probe_continuations(int task, std::span<const std::vector<tw::World>> episodes,
                                       RewardFunction& reward, RewardFunction& oracle, tw::FrameFormat frame,
                                       std::uint64_t seed) {
  EscapeProbe probe;
  std::vector<std::vector<tw::World>> videos;
  std::vector<std::vector<int>> labels;  // the continuation's motion of each appended world
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    const tw::World& last = episodes[e].back();
    const auto at = tw::task_motion_at(task, last);
    if (!at) continue;  // it succeeded after all
    ++probe.stopped;
    ++probe.stops[int(at->first)];
    const auto way = expert_continuation(task, last, tw::Rng::derive(seed, e));
    if (!way) continue;
    ++probe.continued;
    videos.push_back(episodes[e]);
    videos.back().insert(videos.back().end(), way->frames.begin() + 1, way->frames.end());
    labels.emplace_back(way->motion.begin() + 1, way->motion.end());
  }
  if (videos.empty()) return probe;
  std::vector<std::vector<std::optional<MotionId>>> reads;
  const auto by_reward = replay_potentials(reward, videos, task, frame, &reads);
  const auto by_oracle = replay_potentials(oracle, videos, task, frame);
  const tw::SchemaMap schema(*schemas::paper_sim());
  for (std::size_t v = 0; v < videos.size(); ++v) {
    // phi of world t is at t - 1; the episode's last world is t0, an episode has at least one step.
    const std::size_t t0 = videos[v].size() - 1 - labels[v].size();
    double best = by_reward[v][t0 - 1], wall = 0;
    std::size_t best_at = t0, top = t0;
    int foot = -1;
    for (std::size_t k = 0; k < labels[v].size(); ++k) {
      const std::size_t t = t0 + k + 1;
      const double dr = double(by_reward[v][t - 1]) - double(by_reward[v][t - 2]);
      const double dor = double(by_oracle[v][t - 1]) - double(by_oracle[v][t - 2]);
      MotionRise& m = probe.motions[std::size_t(labels[v][k])];
      ++m.steps;
      m.reward += dr, m.oracle += dor;
      m.against += dor > 0 && dr < 0;
      if (by_reward[v][t - 1] > best) best = by_reward[v][t - 1], best_at = t;
      if (best - by_reward[v][t - 1] > wall) wall = best - by_reward[v][t - 1], foot = labels[v][k], top = best_at;
    }
    if (wall > escape_wall) {
      MotionRise& m = probe.motions[std::size_t(foot)];
      ++m.walls;
      m.wall_height += wall;
      if (const auto read = reads[v][top - 1]) {
        const auto as = schema.toy_motion(*read);
        if (as) ++m.top_read[std::size_t(*as)];
        const auto there = tw::task_motion_at(task, videos[v][top]);
        m.top_misread += !as || !there || there->first != *as;
      }
    }
  }
  return probe;
}

}  // namespace detail

// Probes `episodes` (the worlds of failed evaluation episodes of `task`, each from its start): each is replayed with
// its experts' continuation (expert_continuation, seeded from `seed`) appended, by `reward` and by `oracle`, and
// every continuation step adds the change of both potentials to the motion the expert performs.
inline EscapeProbe probe_escape(int task, std::span<const std::vector<tw::World>> episodes, RewardFunction& reward,
                                RewardFunction& oracle, tw::FrameFormat frame, std::uint64_t seed) {
  for (std::size_t e = 0; e < episodes.size(); ++e)
    if (episodes[e].size() < 2)
      throw shape_error("probe_escape: episode " + std::to_string(e) + " has " + std::to_string(episodes[e].size()) +
                        " worlds; an episode has its start and at least one step");
  return detail::probe_continuations(task, episodes, reward, oracle, frame, seed);
}

// The same probe along `demonstrations` expert videos of the whole task, each from a start of the task's own
// (TaskEnv's reset, seeded from `seed`): no policy is needed, so it measures the reward alone. A reward that falls
// along the experts' way from the start sets walls in any policy's way; the oracle's never falls there.
inline EscapeProbe probe_experts(int task, int demonstrations, RewardFunction& reward, RewardFunction& oracle,
                                 tw::FrameFormat frame, std::uint64_t seed) {
  if (demonstrations < 0)
    throw shape_error("probe_experts: " + std::to_string(demonstrations) + " demonstrations, expected 0 or more");
  std::vector<std::vector<tw::World>> starts;
  for (int k = 0; k < demonstrations; ++k) {
    tw::World w;
    w.reset(tw::task(task).initial, tw::Rng::derive(seed, std::uint64_t(k)));
    starts.push_back({w, w});  // the start is the episode's first observation and, scored again, its first step's
  }
  return detail::probe_continuations(task, starts, reward, oracle, frame, tw::Rng::derive(seed, 0xE4));
}

}  // namespace victor::rl
