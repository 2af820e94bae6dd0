// Scoring recorded worlds with a reward function as an environment would have scored them live: the potential
// curves of the figures, and the replays of the escape probe.
#pragma once

#include <algorithm>
#include <optional>
#include <span>
#include <vector>

#include "task_env.hpp"
#include "victor/error.hpp"

namespace victor::rl {

// phi of `reward` along each of `videos` (world snapshots of `task`), all scored in one batch as TaskEnv scores
// its environments: a video's first world starts its episode (reset) and every later one is a step, so
// out[i][t - 1] is phi of videos[i][t]. A video that ends before the longest repeats its last world, whose
// potentials are dropped. With `reads`, (*reads)[i][t - 1] is the motion the reward read at that step
// (RewardFunction::motion_read).
inline std::vector<std::vector<float>> replay_potentials(
    RewardFunction& reward, std::span<const std::vector<tw::World>> videos, int task, tw::FrameFormat frame,
    std::vector<std::vector<std::optional<MotionId>>>* reads = nullptr) {
  const std::size_t n = videos.size();
  std::size_t longest = 0;
  for (const auto& v : videos) {
    if (v.empty()) throw shape_error("replay_potentials: a video has no world");
    longest = std::max(longest, v.size());
  }
  std::vector<WorldObserver> observers;
  for (std::size_t i = 0; i < n; ++i) observers.emplace_back(frame);
  std::vector<Observation> obs(n);
  std::vector<float> rewards(n), potentials(n);
  std::vector<std::vector<float>> out(n);
  if (reads) reads->assign(n, {});
  reward.begin(n);
  for (std::size_t i = 0; i < n; ++i) {
    const tw::World& w = videos[i].front();
    observers[i].observe(w, task, tw::task_success(task, w), reward, obs[i]);
    reward.reset(i, obs[i]);
  }
  for (std::size_t t = 1; t < longest; ++t) {
    for (std::size_t i = 0; i < n; ++i) {
      const tw::World& w = videos[i][std::min(t, videos[i].size() - 1)];
      observers[i].observe(w, task, tw::task_success(task, w), reward, obs[i]);
    }
    reward.step(obs, rewards, potentials);
    for (std::size_t i = 0; i < n; ++i)
      if (t < videos[i].size()) {
        out[i].push_back(potentials[i]);
        if (reads) (*reads)[i].push_back(reward.motion_read(i));
      }
  }
  return out;
}

// phi(o_t) of a reward function along a video of world snapshots, for one task, o_0 included: the video's first
// world starts the episode and is also scored as its first step.
inline std::vector<double> potential_curve(RewardFunction& reward, const std::vector<tw::World>& frames, int task,
                                           tw::FrameFormat frame) {
  if (frames.empty()) throw shape_error("potential_curve: the video has no world");
  std::vector<tw::World> video{frames.front()};
  video.insert(video.end(), frames.begin(), frames.end());
  const std::vector<float> phi = replay_potentials(reward, std::span(&video, 1), task, frame).front();
  return {phi.begin(), phi.end()};
}

}  // namespace victor::rl
