// RewardWrapper: re-exports a reward model's interface and changes one quantity, the reward, through
// a Transform with per-batch state (in the manner of mlpack's reward_clipping.hpp).
#pragma once

#include <memory>
#include <span>
#include <utility>

#include "victor/observation.hpp"

namespace victor {

// Transform: `state_type make_state(n)`, `apply(std::span<const Observation>, std::span<StepInfo>, state_type&)`,
// `reset(state_type&, i)`.
template <class Model, class Transform>
class RewardWrapper {
 public:
  using Task = typename Model::Task;

  class Batch {
   public:
    std::size_t size() const { return inner.size(); }
    const Task& task() const { return inner.task(); }
    typename Model::Batch inner;
    typename Transform::state_type transform;
  };
  using Episode = Batch;
  using evaluator_type = typename Model::evaluator_type;

  RewardWrapper() = default;
  explicit RewardWrapper(Model model, Transform transform = {})
      : model_(std::move(model)), transform_(std::move(transform)) {}

  const Model& inner() const { return model_; }
  const Transform& transform() const { return transform_; }

  template <class Knowledge>
  std::shared_ptr<const Task> prepare(Knowledge&& k) const { return model_.prepare(std::forward<Knowledge>(k)); }

  Batch begin_batch(std::shared_ptr<const Task> task, std::size_t n) const {
    return Batch{model_.begin_batch(std::move(task), n), transform_.make_state(n)};
  }
  Episode begin(std::shared_ptr<const Task> task) const { return begin_batch(std::move(task), 1); }
  template <class Knowledge>
  Episode begin(Knowledge&& k) const { return begin(prepare(std::forward<Knowledge>(k))); }

  void reset(Batch& b, std::size_t i) const {
    model_.reset(b.inner, i);
    transform_.reset(b.transform, i);
  }

  void step(Batch& b, std::span<const Observation> obs, std::span<StepInfo> out) const {
    model_.step(b.inner, obs, out);
    transform_.apply(obs, out, b.transform);
  }
  StepInfo step(Episode& e, const Observation& obs) const {
    StepInfo info;
    step(e, std::span<const Observation>(&obs, 1), std::span<StepInfo>(&info, 1));
    return info;
  }

 private:
  Model model_{};
  Transform transform_{};
};

}  // namespace victor
