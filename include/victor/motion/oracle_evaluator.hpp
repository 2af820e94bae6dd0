// OracleMotionEvaluator: reads the ground-truth motion annotation of each observation, so the whole
// reward pipeline runs end to end without a learned Motion Progress Evaluator.
#pragma once

#include <algorithm>
#include <span>
#include <vector>

#include "victor/knowledge/task_knowledge.hpp"
#include "victor/observation.hpp"

namespace victor {

struct OracleMotionEvaluator {
  struct task_type {
    std::vector<std::vector<MotionId>> stage_motions;  // the candidates L^M of every stage
  };
  struct workspace_type {};

  task_type prepare(const TaskKnowledge& k) const {
    task_type t;
    for (const auto& st : k.stages) t.stage_motions.push_back(st.motions);
    return t;
  }
  workspace_type make_workspace(const task_type&, std::size_t) const { return {}; }

  // The annotated motion when it is a candidate of the detected stage (confidence 1); otherwise, as
  // for an unconfident frame in §4.3, the first motion with zero progress and confidence 0.
  void evaluate(const task_type& t, std::span<const Observation> obs, std::span<const StageIndex> stages,
                std::span<MotionEstimate> out, workspace_type&) const {
    for (std::size_t i = 0; i < obs.size(); ++i) {
      out[i] = MotionEstimate{0, 0.0f, 0.0f};
      const MotionAnnotation* a = obs[i].motion;
      if (!a || stages[i] < 0 || std::size_t(stages[i]) >= t.stage_motions.size()) continue;
      const auto& candidates = t.stage_motions[stages[i]];
      const auto it = std::find(candidates.begin(), candidates.end(), a->motion);
      if (it == candidates.end()) continue;
      out[i] = MotionEstimate{int(it - candidates.begin()), std::clamp(a->progress, 0.0f, 1.0f), 1.0f};
    }
  }
};

}  // namespace victor
