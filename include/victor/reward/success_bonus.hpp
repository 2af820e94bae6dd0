// SuccessBonus: adds the sparse task-success reward on top of the shaped reward, as the paper's
// policy learning does (§5.2: "a sparse reward as a signal for task success").
#pragma once

#include <span>

#include "victor/reward/reward_wrapper.hpp"

namespace victor {

struct SuccessBonus {
  float bonus = 1.0f;

  struct state_type {};
  state_type make_state(std::size_t) const { return {}; }
  void reset(state_type&, std::size_t) const {}
  void apply(std::span<const Observation>, std::span<StepInfo> out, state_type&) const {
    for (auto& info : out)
      if (info.success) info.reward += bonus;
  }
};

template <class Model>
using WithSuccessBonus = RewardWrapper<Model, SuccessBonus>;

}  // namespace victor
