// Half of a perfect Motion Progress Evaluator, to split `victor`'s gap to `victor-oracle` between the MPE's
// two heads (§4.3): `victor-oracle-motion` reads the annotated motion (OracleMotionEvaluator) and the learned
// progress towards it; `victor-oracle-progress` reads the learned motion* with the annotation's progress for it.
// Whichever half the learned MPE keeps is then the one to blame for what is lost against the ceiling.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/concepts.hpp"
#include "victor/error.hpp"
#include "victor/motion/oracle_evaluator.hpp"

namespace victor::rl {

// A Selection that takes the candidate its state was given before the evaluator ran (the annotated one), and
// the paper's argmax when none was given.
struct GivenSelection {
  struct state_type {
    int given = -1;
  };

  int operator()(std::span<const float> similarity, StageIndex stage, const state_type& s) const {
    if (s.given < 0) return int(std::max_element(similarity.begin(), similarity.end()) - similarity.begin());
    if (std::size_t(s.given) >= similarity.size())
      throw shape_error("GivenSelection: candidate " + std::to_string(s.given) + " was given, stage " +
                        std::to_string(stage) + " has " + std::to_string(similarity.size()));
    return s.given;
  }
};

enum class OracleHalf {
  motion,    // the annotated motion, the learned progress towards it
  progress,  // the learned motion* and confidence, the annotated progress
};

// A MotionEvaluator over a learned one (MotionProgressEvaluator) and the annotation. With OracleHalf::motion the
// learned evaluator's Selection must be GivenSelection, and its lambda_c below every confidence, so that it reads
// the progress of whatever motion it is given; the oracle's confidence stands. With OracleHalf::progress motion*
// is the learned one (the stage's first on an unconfident frame, §4.3), and its progress is what the annotation
// says of that motion: 1 for a motion before the annotated one (done, as the hierarchical potential counts it),
// the annotated progress at it, 0 past it or where the annotation names no candidate of the stage.
template <OracleHalf Half, class Learned>
class HalfOracleEvaluator {
 public:
  struct task_type {
    OracleMotionEvaluator::task_type oracle;
    typename Learned::task_type learned;
  };
  struct workspace_type {
    typename Learned::workspace_type learned;
    std::vector<MotionEstimate> truth;  // the oracle's estimate of every observation of the batch
  };

  explicit HalfOracleEvaluator(Learned learned) : learned_(std::move(learned)) {}

  const Learned& learned() const { return learned_; }

  task_type prepare(const TaskKnowledge& k) const { return {oracle_.prepare(k), learned_.prepare(k)}; }
  workspace_type make_workspace(const task_type& t, std::size_t n) const {
    return {learned_.make_workspace(t.learned, n), std::vector<MotionEstimate>(n)};
  }
  void reset(workspace_type& ws, std::size_t i) const {
    if constexpr (requires { learned_.reset(ws.learned, i); }) learned_.reset(ws.learned, i);
  }

  void evaluate(const task_type& t, std::span<const Observation> obs, std::span<const StageIndex> stages,
                std::span<MotionEstimate> out, workspace_type& ws) const {
    ws.truth.resize(obs.size());
    OracleMotionEvaluator::workspace_type none;
    oracle_.evaluate(t.oracle, obs, stages, ws.truth, none);
    if constexpr (Half == OracleHalf::motion) {
      // Another batch: a fresh memory, as the learned evaluator would start it, so that the given motions stay.
      if (ws.learned.memory.size() != obs.size()) ws.learned = learned_.make_workspace(t.learned, obs.size());
      for (std::size_t i = 0; i < obs.size(); ++i)
        ws.learned.memory[i].given = ws.truth[i].confidence > 0 ? ws.truth[i].motion : -1;
    }
    learned_.evaluate(t.learned, obs, stages, out, ws.learned);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const MotionEstimate& truth = ws.truth[i];
      if constexpr (Half == OracleHalf::motion) {
        out[i] = truth.confidence > 0 ? MotionEstimate{truth.motion, out[i].progress, truth.confidence} : truth;
      } else {
        const int read = out[i].motion;
        out[i].progress = truth.confidence <= 0 ? 0.0f : read < truth.motion ? 1.0f : read == truth.motion ? truth.progress : 0.0f;
      }
    }
  }

 private:
  Learned learned_;
  OracleMotionEvaluator oracle_;
};

}  // namespace victor::rl
