// A batch of toy worlds doing one task, as PPO's vectorised environment: discrete actions, the
// state vector as observation, the task's success as termination, and rewards from any reward
// function scored through one batched step per environment step (§5.2).
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "experts.hpp"
#include "observation.hpp"
#include "ppo/ppo.hpp"
#include "render.hpp"
#include "tasks.hpp"
#include "victor/knowledge/schema_json.hpp"
#include "victor/observation.hpp"
#include "world.hpp"

namespace victor::rl {

namespace tw = victor::toyworld;

// A reward function over a batch of environments of one task (the names of `experiment --rewards`).
// The shaped reward it gives excludes the success bonus, which the environment adds.
class RewardFunction {
 public:
  virtual ~RewardFunction() = default;
  virtual bool needs_frames() const = 0;
  virtual bool needs_motion() const { return false; }  // the oracle motion annotation (`victor-oracle`)
  virtual void begin(std::size_t n) = 0;  // a batch of n environments
  // Environment i starts an episode from `first` (o_0; the frame is only valid during the call).
  virtual void reset(std::size_t i, const Observation& first) = 0;
  // Every environment's shaped reward and potential phi(o_t), the potential scaled to [0, 1] over the task.
  virtual void step(std::span<const Observation> obs, std::span<float> reward, std::span<float> potential) = 0;
  // The schema motion environment i's last step was read as (motion* of the detected stage, §4.3): nullopt for a
  // reward that reads no motion, and once every stage is done.
  virtual std::optional<MotionId> motion_read(std::size_t) const { return std::nullopt; }
};

// The ground truth of one world as the reward models see it (the paper trains policies with a
// ground-truth detector, §5.1): object states, and only what `reward` reads besides: the rendered
// frame and boxes, and the oracle motion annotation (for `victor-oracle`).
class WorldObserver {
 public:
  explicit WorldObserver(tw::FrameFormat frame)
      : observer_(*schemas::paper_sim(), frame.size, frame.size, frame.views) {}
  void observe(const tw::World& w, int task, bool success, const RewardFunction& reward, Observation& out) {
    std::optional<std::pair<tw::Motion, float>> motion;
    if (reward.needs_motion()) motion = tw::task_motion_at(task, w);
    out = reward.needs_frames() ? observer_.observe(w, success, motion) : observer_.observe_states(w, success, motion);
  }

 private:
  tw::Observer observer_;
};

struct TaskEnvConfig {
  int task = 0;               // index into toyworld::task_names
  std::size_t envs = 16;
  int horizon = 0;            // steps per episode; 0 = from the task's expert (see default_horizon)
  float success_bonus = 1.f;  // the sparse success signal on top of the shaping (§5.2)
  tw::FrameFormat frame;
  std::uint64_t seed = 0;
  // Keep the worlds of each environment's last finished episode (TaskEnv::last_episode), e.g. to replay where
  // evaluation episodes end (escape_probe.hpp).
  bool keep_episodes = false;
};

// Three times the longest of a few expert demonstrations, and at least 40 steps: room to explore
// without letting failed episodes dominate the budget.
inline int default_horizon(int task) {
  std::size_t longest = 0;
  for (std::uint64_t s = 0; s < 5; ++s) longest = std::max(longest, tw::run_task(task, 1000 + s).frames.size());
  return std::max(40, int(3 * longest));
}

class TaskEnv {
 public:
  TaskEnv(const TaskEnv&) = delete;  // observations point into the observers
  TaskEnv& operator=(const TaskEnv&) = delete;
  TaskEnv(const TaskEnvConfig& config, std::shared_ptr<RewardFunction> reward)
      : config_(config), reward_(std::move(reward)), worlds_(config.envs), time_(config.envs, 0),
        success_(config.envs, 0), potential_(config.envs, 0.f), reward_buf_(config.envs, 0.f),
        episode_(config.envs), last_episode_(config.envs) {
    tw::task(config.task);  // validates the index
    if (config_.horizon <= 0) config_.horizon = default_horizon(config.task);
    for (std::size_t i = 0; i < config.envs; ++i) observers_.emplace_back(config.frame);
    obs_.resize(config.envs);
  }

  std::size_t size() const { return worlds_.size(); }
  int obs_dim() const { return tw::sv::size; }
  int actions() const { return tw::action_count; }
  int horizon() const { return config_.horizon; }
  const tw::World& world(std::size_t i) const { return worlds_[i]; }
  std::span<const float> potentials() const { return potential_; }
  // The worlds of environment i's last finished episode, from its start; empty before one finishes or without
  // TaskEnvConfig::keep_episodes.
  const std::vector<tw::World>& last_episode(std::size_t i) const { return last_episode_.at(i); }

  void reset(Mat<float>& obs) {
    reward_->begin(size());
    obs.resize(Eigen::Index(size()), obs_dim());
    for (std::size_t i = 0; i < size(); ++i) {
      start(i);
      write_state(i, obs);
    }
  }

  void step(std::span<const int> actions, VecStep& out) {
    const auto n = size();
    out.obs.resize(Eigen::Index(n), obs_dim());
    out.final_obs.resize(Eigen::Index(n), obs_dim());
    out.reward.assign(n, 0.f);
    out.terminated.assign(n, 0);
    out.truncated.assign(n, 0);
    out.success.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      worlds_[i].step(tw::Action(std::clamp(actions[i], 0, tw::action_count - 1)));
      ++time_[i];
      if (config_.keep_episodes) episode_[i].push_back(worlds_[i]);
      success_[i] = tw::task_success(config_.task, worlds_[i]);
      observers_[i].observe(worlds_[i], config_.task, success_[i], *reward_, obs_[i]);
    }
    reward_->step(obs_, reward_buf_, potential_);
    for (std::size_t i = 0; i < n; ++i) {
      out.reward[i] = reward_buf_[i] + (success_[i] ? config_.success_bonus : 0.f);
      out.success[i] = success_[i];
      out.terminated[i] = success_[i];
      out.truncated[i] = !success_[i] && time_[i] >= config_.horizon;
      if (out.terminated[i] || out.truncated[i]) {
        if (config_.keep_episodes) last_episode_[i] = std::move(episode_[i]);
        write_state(i, out.final_obs);
        start(i);
      }
      write_state(i, out.obs);
    }
  }

 private:
  void start(std::size_t i) {
    worlds_[i].reset(tw::task(config_.task).initial, tw::Rng::derive(config_.seed, ++episodes_));
    time_[i] = 0;
    if (config_.keep_episodes) episode_[i].assign(1, worlds_[i]);
    observers_[i].observe(worlds_[i], config_.task, false, *reward_, obs_[i]);
    reward_->reset(i, obs_[i]);
  }
  void write_state(std::size_t i, Mat<float>& m) const {
    float v[tw::sv::size];
    worlds_[i].state_vector(std::span<float, tw::sv::size>(v));
    for (int k = 0; k < tw::sv::size; ++k) m(Eigen::Index(i), k) = v[k];
  }

  TaskEnvConfig config_;
  std::shared_ptr<RewardFunction> reward_;
  std::vector<tw::World> worlds_;
  std::vector<WorldObserver> observers_;
  std::vector<Observation> obs_;
  std::vector<int> time_;
  std::vector<std::uint8_t> success_;
  std::vector<float> potential_, reward_buf_;
  std::vector<std::vector<tw::World>> episode_, last_episode_;
  std::uint64_t episodes_ = 0;
};

}  // namespace victor::rl
