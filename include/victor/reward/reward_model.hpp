// RewardModel: the VICtoR reward model composed at compile time from its policies (§4): object
// states -> stage (§4.2), motion and progress (§4.3), potential and shaping (§4.4).
#pragma once

#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/concepts.hpp"
#include "victor/motion/oracle_evaluator.hpp"
#include "victor/reward/potentials.hpp"
#include "victor/stage/exact_match.hpp"
#include "victor/stage/ground_truth_states.hpp"

namespace victor {

template <StateEstimator States = GroundTruthStates, StageMatchingRule Matcher = ExactMatch,
          MotionEvaluator Evaluator = OracleMotionEvaluator, PotentialFormula Potential = Hierarchical>
class RewardModel {
 public:
  // A task prepared once and shared by every episode of it: the knowledge and the evaluator's
  // per-task cache (e.g. the text embedding of every motion).
  class Task {
   public:
    const TaskKnowledge& knowledge() const { return knowledge_; }
    const typename Evaluator::task_type& evaluator_cache() const { return evaluator_; }

   private:
    friend RewardModel;
    Task(TaskKnowledge k, typename Evaluator::task_type e) : knowledge_(std::move(k)), evaluator_(std::move(e)) {}
    TaskKnowledge knowledge_;
    typename Evaluator::task_type evaluator_;
  };

  // The per-run state of N environments doing one task; everything a step needs is allocated here,
  // so steps allocate nothing. A single episode is a batch of one.
  class Batch {
   public:
    std::size_t size() const { return matcher_.size(); }
    const Task& task() const { return *task_; }
    const std::shared_ptr<const Task>& shared_task() const { return task_; }

   private:
    friend RewardModel;
    std::shared_ptr<const Task> task_;
    std::vector<typename Matcher::state_type> matcher_;
    std::vector<float> last_potential_;
    std::vector<char> started_;
    typename States::workspace_type states_ws_;
    typename Evaluator::workspace_type evaluator_ws_;
    std::vector<ObjectStates> states_;
    std::vector<StageIndex> stages_;
    std::vector<MotionEstimate> estimates_;
  };
  using Episode = Batch;
  using evaluator_type = Evaluator;  // e.g. so a caller knows whether observations need motion annotations

  RewardModel() = default;
  explicit RewardModel(States states, Matcher matcher = {}, Evaluator evaluator = {}, Potential potential = {},
                       float gamma = 1.0f)
      : states_(std::move(states)), matcher_(std::move(matcher)), evaluator_(std::move(evaluator)),
        potential_(std::move(potential)), gamma_(gamma) {}

  const States& state_estimator() const { return states_; }
  const Matcher& matcher() const { return matcher_; }
  const Evaluator& evaluator() const { return evaluator_; }
  const Potential& potential() const { return potential_; }
  float gamma() const { return gamma_; }

  std::shared_ptr<const Task> prepare(TaskKnowledge k) const {
    if (!k.schema) throw schema_error("RewardModel::prepare: the task knowledge has no schema");
    if (k.stages.empty()) throw schema_error("RewardModel::prepare: stages: the list is empty");
    auto cache = evaluator_.prepare(k);
    return std::shared_ptr<const Task>(new Task(std::move(k), std::move(cache)));
  }

  Batch begin_batch(std::shared_ptr<const Task> task, std::size_t n) const {
    if (!task) throw error("RewardModel::begin_batch: no task");
    Batch b;
    b.matcher_.assign(n, typename Matcher::state_type{});
    b.last_potential_.assign(n, 0.0f);
    b.started_.assign(n, 0);
    b.states_ws_ = states_.make_workspace(*task->knowledge().schema, n);
    b.evaluator_ws_ = evaluator_.make_workspace(task->evaluator_, n);
    b.states_.assign(n, ObjectStates(task->knowledge().schema->objects.size()));
    b.stages_.assign(n, 0);
    b.estimates_.assign(n, MotionEstimate{});
    b.task_ = std::move(task);
    return b;
  }
  Episode begin(std::shared_ptr<const Task> task) const { return begin_batch(std::move(task), 1); }
  Episode begin(TaskKnowledge k) const { return begin(prepare(std::move(k))); }

  // Starts a new episode for environment i of the batch (same task).
  void reset(Batch& b, std::size_t i) const {
    b.matcher_.at(i) = typename Matcher::state_type{};
    b.started_[i] = 0;
    // A state estimator or evaluator that remembers per environment (ClassifierStates' hold rule,
    // FilteredSelection) forgets it too.
    if constexpr (requires { states_.reset(b.states_ws_, i); }) states_.reset(b.states_ws_, i);
    if constexpr (requires { evaluator_.reset(b.evaluator_ws_, i); }) evaluator_.reset(b.evaluator_ws_, i);
  }

  // One step of every environment of the batch. The first step of an episode has reward 0 and
  // sets phi(o_0); later ones give r_t = gamma * phi(o_t) - phi(o_{t-1}) (§4.4, Ng et al.).
  void step(Batch& b, std::span<const Observation> obs, std::span<StepInfo> out) const {
    const std::size_t n = b.size();
    if (obs.size() != n || out.size() != n)
      throw shape_error("RewardModel::step: a batch of " + std::to_string(n) + " environments got " +
                        std::to_string(obs.size()) + " observations and room for " + std::to_string(out.size()) +
                        " results");
    const TaskKnowledge& k = b.task_->knowledge_;
    const StageIndex goal = StageIndex(k.stage_count());
    states_.estimate(obs, std::span<ObjectStates>(b.states_), b.states_ws_);
    for (std::size_t i = 0; i < n; ++i)
      b.stages_[i] = obs[i].task_success ? goal : StageIndex(matcher_.match(k, b.states_[i], b.matcher_[i]));
    evaluator_.evaluate(b.task_->evaluator_, obs, std::span<const StageIndex>(b.stages_),
                        std::span<MotionEstimate>(b.estimates_), b.evaluator_ws_);
    for (std::size_t i = 0; i < n; ++i) {
      if (b.stages_[i] == goal) b.estimates_[i] = MotionEstimate{0, 0.0f, 1.0f};  // no motion is left to do
      const MotionEstimate& m = b.estimates_[i];
      const float phi = float(potential_(k, b.stages_[i], m));
      if (!std::isfinite(phi) || !std::isfinite(m.progress) || !std::isfinite(m.confidence))
        throw shape_error("RewardModel::step: environment " + std::to_string(i) + " gave a non-finite value (progress " +
                          std::to_string(m.progress) + ", confidence " + std::to_string(m.confidence) +
                          ", potential " + std::to_string(phi) + "); check the encoder's embeddings for NaN");
      const float reward = b.started_[i] ? gamma_ * phi - b.last_potential_[i] : 0.0f;
      b.last_potential_[i] = phi;
      b.started_[i] = 1;
      out[i] = StepInfo{reward, phi, b.stages_[i], m.motion, m.progress, m.confidence, b.stages_[i] == goal};
    }
  }

  StepInfo step(Episode& e, const Observation& obs) const {
    StepInfo info;
    step(e, std::span<const Observation>(&obs, 1), std::span<StepInfo>(&info, 1));
    return info;
  }

 private:
  States states_{};
  Matcher matcher_{};
  Evaluator evaluator_{};
  Potential potential_{};
  float gamma_ = 1.0f;  // the paper shapes with gamma = 1
};

// The whole pipeline on ground truth: for tests, demos and as the upper bound of a learned model.
using OracleVictor = RewardModel<GroundTruthStates, ExactMatch, OracleMotionEvaluator, Hierarchical>;

}  // namespace victor
