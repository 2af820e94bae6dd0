// A reward function watched by the ceiling: it gives `reward`'s rewards and potentials unchanged, and reads
// `victor-oracle`'s potential of the same observations beside them. Where a policy ends, the first is the
// progress the reward believed and the second the progress the world shows; a policy that parks where the
// reward overrates the state (issue 5's notes: an empty gripper over the open tray, read as placing the
// block) ends with the first well above the second.
#pragma once

#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "task_env.hpp"
#include "victor/error.hpp"

namespace victor::rl {

class OracleWatch final : public RewardFunction {
 public:
  OracleWatch(std::shared_ptr<RewardFunction> reward, std::shared_ptr<RewardFunction> oracle)
      : reward_(std::move(reward)), oracle_(std::move(oracle)) {
    if (!reward_ || !oracle_) throw error("OracleWatch: a reward function and the oracle are required");
  }
  bool needs_frames() const override { return reward_->needs_frames() || oracle_->needs_frames(); }
  bool needs_motion() const override { return true; }  // the oracle reads the annotation
  void begin(std::size_t n) override {
    reward_->begin(n), oracle_->begin(n);
    oracle_reward_.assign(n, 0.f), oracle_potential_.assign(n, 0.f);
  }
  void reset(std::size_t i, const Observation& first) override { reward_->reset(i, first), oracle_->reset(i, first); }
  void step(std::span<const Observation> obs, std::span<float> reward, std::span<float> potential) override {
    reward_->step(obs, reward, potential);
    oracle_->step(obs, oracle_reward_, oracle_potential_);
  }
  // The oracle's potential of every environment's last observation, in [0, 1] over the task.
  std::span<const float> oracle_potentials() const { return oracle_potential_; }

 private:
  std::shared_ptr<RewardFunction> reward_, oracle_;
  std::vector<float> oracle_reward_, oracle_potential_;
};

}  // namespace victor::rl
