// Beyond the paper: the learned progress read with a memory of the environment's earlier frames in the same
// motion*. The paper reads every frame on its own (§4.3), and the learned progress wobbles from one frame to the
// next: along expert demonstrations it falls on 9-26% of the steps where the annotated progress rises, against
// 0-2% for victor-oracle-progress, which read with the learned motion* succeeded on 8.76 of the 11 tasks against
// victor's 4.41 (issue 5's notes). The hierarchical potential stays a telescoping sum of rewards (§4.4), so no
// memory lets a policy gather reward by going round in circles. `victor` and its ablations take it with
// MpeSettings::progress_memory; neither memory raised PPO's success there.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/concepts.hpp"
#include "victor/error.hpp"

namespace victor::rl {

// How a frame's progress reading p combines with the remembered one q of the same stage and motion*: held, the
// furthest read so far, max(q, p), so that progress once shown is not lost until motion* changes; otherwise the
// moving average ema q + (1 - ema) p. ema 0 without held reads each frame on its own, as the paper does.
struct ProgressMemory {
  float ema = 0;
  bool held = false;

  bool active() const { return held || ema != 0; }
  void check() const {
    if (!(ema >= 0 && ema < 1)) throw error("ProgressMemory: ema must lie in [0, 1), got " + std::to_string(ema));
    if (held && ema != 0) throw error("ProgressMemory: held and ema are two memories; give one");
  }
  float operator()(float remembered, float read) const {
    return held ? std::max(remembered, read) : ema * remembered + (1 - ema) * read;
  }
};

// A MotionEvaluator over a learned one whose progress it reads through a ProgressMemory per environment. The
// memory starts afresh at an environment's reset, at a stage change and whenever motion* changes.
template <class Learned>
class RememberedProgressEvaluator {
 public:
  using task_type = typename Learned::task_type;
  struct Trace {
    StageIndex stage = -1;  // -1: nothing remembered
    int motion = 0;
    float progress = 0;
  };
  struct workspace_type {
    typename Learned::workspace_type learned;
    std::vector<Trace> trace;  // per environment of the batch
  };

  RememberedProgressEvaluator(Learned learned, ProgressMemory memory)
      : learned_(std::move(learned)), memory_(memory) {
    memory_.check();
  }

  const Learned& learned() const { return learned_; }

  task_type prepare(const TaskKnowledge& k) const { return learned_.prepare(k); }
  workspace_type make_workspace(const task_type& t, std::size_t n) const {
    return {learned_.make_workspace(t, n), std::vector<Trace>(n)};
  }
  void reset(workspace_type& ws, std::size_t i) const {
    if constexpr (requires { learned_.reset(ws.learned, i); }) learned_.reset(ws.learned, i);
    if (i < ws.trace.size()) ws.trace[i] = {};
  }

  void evaluate(const task_type& t, std::span<const Observation> obs, std::span<const StageIndex> stages,
                std::span<MotionEstimate> out, workspace_type& ws) const {
    if (ws.trace.size() != obs.size()) ws.trace.assign(obs.size(), {});  // another batch: no memory
    learned_.evaluate(t, obs, stages, out, ws.learned);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      Trace& tr = ws.trace[i];
      MotionEstimate& e = out[i];
      if (tr.stage == stages[i] && tr.motion == e.motion) e.progress = memory_(tr.progress, e.progress);
      tr = {stages[i], e.motion, e.progress};
    }
  }

 private:
  Learned learned_;
  ProgressMemory memory_;
};

}  // namespace victor::rl
