// The two ways reward functions give PPO its reward: a victor::RewardModel (which shapes itself,
// §4.4), or a potential alone shaped here as r_t = gamma * phi(o_t) - phi(o_{t-1}) (the baselines, "we apply
// the same reward shaping method for LIV and LOReL", §5.1); the sparse reward, which adds nothing; and the
// mean of several.
#pragma once

#include <algorithm>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "task_env.hpp"
#include "videos.hpp"
#include "victor/knowledge/task_knowledge.hpp"

namespace victor::rl {

// Only the environment's success bonus: the Sparse baseline.
class SparseReward final : public RewardFunction {
 public:
  bool needs_frames() const override { return false; }
  void begin(std::size_t) override {}
  void reset(std::size_t, const Observation&) override {}
  void step(std::span<const Observation> obs, std::span<float> reward, std::span<float> potential) override {
    for (std::size_t i = 0; i < obs.size(); ++i) {
      reward[i] = 0;
      potential[i] = obs[i].task_success ? 1.f : 0.f;
    }
  }
};

// What a reward model reads from an observation beyond its object states.
struct ObservationNeeds {
  bool frames = false;
  bool motion = false;  // the geometric motion annotation, which only an OracleMotionEvaluator reads
};

// Any victor::RewardModel (or wrapper) for one task; potentials and rewards are divided by the
// potential's maximum so that every reward function spans [0, 1] over a task.
template <class Model>
class ModelReward final : public RewardFunction {
 public:
  ModelReward(Model model, TaskKnowledge knowledge, ObservationNeeds needs)
      : model_(std::move(model)), task_(model_.prepare(std::move(knowledge))), needs_(needs),
        scale_(1.f / model_.potential().maximum(task_->knowledge())) {}

  bool needs_frames() const override { return needs_.frames; }
  bool needs_motion() const override { return needs_.motion; }
  void begin(std::size_t n) override {
    batch_.emplace(model_.begin_batch(task_, n));
    infos_.resize(n);
  }
  // The model's first step of an episode sets phi(o_0) from the observation after the first action.
  void reset(std::size_t i, const Observation&) override { model_.reset(*batch_, i); }
  void step(std::span<const Observation> obs, std::span<float> reward, std::span<float> potential) override {
    model_.step(*batch_, obs, infos_);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      reward[i] = infos_[i].reward * scale_;
      potential[i] = infos_[i].potential * scale_;
    }
  }
  std::optional<MotionId> motion_read(std::size_t i) const override {
    const auto& stages = task_->knowledge().stages;
    const StepInfo& s = infos_.at(i);
    if (s.stage < 0 || std::size_t(s.stage) >= stages.size()) return std::nullopt;
    return stages[std::size_t(s.stage)].motions.at(std::size_t(s.motion));
  }

 private:
  Model model_;
  std::shared_ptr<const typename Model::Task> task_;
  ObservationNeeds needs_;
  float scale_;
  std::optional<typename Model::Batch> batch_;
  std::vector<StepInfo> infos_;
};

// The mean of several reward functions of one task: its potential is the mean of theirs, and so is its reward,
// since a mean of shaped rewards is the shaping of the mean potential. Members see every observation.
class MeanReward final : public RewardFunction {
 public:
  explicit MeanReward(std::vector<std::shared_ptr<RewardFunction>> members) : members_(std::move(members)) {
    if (members_.empty()) throw error("MeanReward: no member reward function");
  }
  bool needs_frames() const override {
    return std::any_of(members_.begin(), members_.end(), [](const auto& m) { return m->needs_frames(); });
  }
  bool needs_motion() const override {
    return std::any_of(members_.begin(), members_.end(), [](const auto& m) { return m->needs_motion(); });
  }
  void begin(std::size_t n) override {
    for (auto& m : members_) m->begin(n);
  }
  void reset(std::size_t i, const Observation& first) override {
    for (auto& m : members_) m->reset(i, first);
  }
  void step(std::span<const Observation> obs, std::span<float> reward, std::span<float> potential) override {
    const std::size_t n = obs.size();
    reward_.resize(n), potential_.resize(n);
    std::fill(reward.begin(), reward.end(), 0.f);
    std::fill(potential.begin(), potential.end(), 0.f);
    const float share = 1.f / float(members_.size());
    for (auto& m : members_) {
      m->step(obs, reward_, potential_);
      for (std::size_t i = 0; i < n; ++i) reward[i] += share * reward_[i], potential[i] += share * potential_[i];
    }
  }

 private:
  std::vector<std::shared_ptr<RewardFunction>> members_;
  std::vector<float> reward_, potential_;
};

// A reward model that gives only a potential, shaped with gamma = 1 as the paper does, or another gamma. Raw
// potentials are mapped linearly so that the task's expert demonstrations run from 0 at their first
// frame to 1 at their last (on average), putting every baseline on the scale of the success bonus.
class ShapedPotential : public RewardFunction {
 public:
  bool needs_frames() const override { return true; }
  void begin(std::size_t n) override { last_.assign(n, 0.f); }
  void reset(std::size_t i, const Observation& first) override {
    start_episode(i, first);
    potentials(std::span<const Observation>(&first, 1), std::span<float>(&last_[i], 1), i);
  }
  void step(std::span<const Observation> obs, std::span<float> reward, std::span<float> potential) override {
    potentials(obs, potential, 0);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      reward[i] = gamma_ * potential[i] - last_[i];
      last_[i] = potential[i];
    }
  }

  void shape_with(float gamma) { gamma_ = gamma; }

  // Fits the linear map on up to `limit` demonstrations of `task` (videos labelled with the task index).
  void calibrate(const VideoSet& demos, int task, int limit = 20) {
    double first = 0, last = 0;
    int n = 0;
    begin(1);
    for (const TrainingVideo& v : demos.videos) {
      if (v.motion != task || n >= limit) continue;
      Observation o0, ot;
      o0.frame = v.frames.front();
      ot.frame = v.frames.back();
      start_episode(0, o0);
      float a = 0, b = 0;
      raw_potentials(std::span<const Observation>(&o0, 1), std::span<float>(&a, 1), 0);
      raw_potentials(std::span<const Observation>(&ot, 1), std::span<float>(&b, 1), 0);
      first += a, last += b, ++n;
    }
    if (n == 0) throw schema_error("ShapedPotential::calibrate: no demonstration of task " + std::to_string(task));
    offset_ = float(first / n);
    const double span = (last - first) / n;
    scale_ = std::abs(span) > 1e-6 ? float(1.0 / span) : 1.f;
  }

 protected:
  // The model's own potential of every observation; obs[k] belongs to environment first_env + k.
  virtual void raw_potentials(std::span<const Observation> obs, std::span<float> out, std::size_t first_env) = 0;
  // Remembers what a potential needs from o_0 (LOReL compares o_t with it).
  virtual void start_episode(std::size_t, const Observation&) {}

 private:
  void potentials(std::span<const Observation> obs, std::span<float> out, std::size_t first_env) {
    raw_potentials(obs, out, first_env);
    for (auto& v : out) v = (v - offset_) * scale_;
  }

  std::vector<float> last_;
  float offset_ = 0, scale_ = 1, gamma_ = 1;
};

}  // namespace victor::rl
