// ExactMatch, the paper's stage rule (§4.2): a stage matches iff every object state equals that
// stage's environment; no match gives the initial stage, the goal environment gives #stages.
#pragma once

#include "victor/knowledge/task_knowledge.hpp"

namespace victor {

// Stages with identical environments (reach or pick stages change no object state, DESIGN
// ambiguity 5) are resolved to the EARLIEST matching stage, so the rule never claims more progress
// than the object states prove; the goal is reported only when no stage has its environment,
// which happens when the last stage changes no object state (its motions then carry the progress).
struct ExactMatch {
  struct state_type {};

  StageIndex match(const TaskKnowledge& k, const ObjectStates& states, state_type&) const {
    for (std::size_t i = 0; i < k.stages.size(); ++i)
      if (k.stages[i].environment == states) return StageIndex(i);
    if (k.goal == states) return StageIndex(k.stages.size());
    return 0;
  }
};

}  // namespace victor
