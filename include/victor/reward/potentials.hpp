// Potential formulas phi(o_t) (§4.4): the paper's hierarchical potential, the Stage baseline, the
// stage+motion ablation of Table 3, and the sparse potential.
#pragma once

#include "victor/knowledge/task_knowledge.hpp"
#include "victor/observation.hpp"

namespace victor {

// phi = lambda_m * (motions of all preceding stages + motion) + progress, with the paper's progress
// expressed as lambda_m * MotionEstimate::progress (a fraction; DESIGN ambiguities 1 and 2). The
// sum runs over stages i < stage ("total number of preceding motions"), so phi rises by lambda_m
// per motion and reaches lambda_m * #motions at the goal.
struct Hierarchical {
  float lambda_m = 36.0f;  // Table 14

  float operator()(const TaskKnowledge& k, StageIndex stage, const MotionEstimate& m) const {
    if (stage >= StageIndex(k.stage_count())) return maximum(k);
    return lambda_m * (float(k.motions_before(stage)) + float(m.motion) + m.progress);
  }
  float maximum(const TaskKnowledge& k) const { return lambda_m * float(k.total_motions()); }
};

// The Stage baseline (§5.1) and the stage-only row of Table 3: phi = the stage number.
struct StageOnly {
  float operator()(const TaskKnowledge&, StageIndex stage, const MotionEstimate&) const { return float(stage); }
  float maximum(const TaskKnowledge& k) const { return float(k.stage_count()); }
};

// Table 3's stage + motion row: the hierarchical potential without in-motion progress.
struct StageMotion {
  float lambda_m = 36.0f;

  float operator()(const TaskKnowledge& k, StageIndex stage, const MotionEstimate& m) const {
    if (stage >= StageIndex(k.stage_count())) return maximum(k);
    return lambda_m * (float(k.motions_before(stage)) + float(m.motion));
  }
  float maximum(const TaskKnowledge& k) const { return lambda_m * float(k.total_motions()); }
};

// The sparse reward as a potential: 1 once the task is done, else 0.
struct Sparse {
  float operator()(const TaskKnowledge& k, StageIndex stage, const MotionEstimate&) const {
    return stage >= StageIndex(k.stage_count()) ? 1.0f : 0.0f;
  }
  float maximum(const TaskKnowledge&) const { return 1.0f; }
};

}  // namespace victor
