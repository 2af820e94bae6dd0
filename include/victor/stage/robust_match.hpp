// RobustMatch: a stage rule for real detectors. An unknown state (a missed detection) matches any
// state, a new stage must be seen for `persistence` consecutive frames before it is taken (so a
// one-frame flicker changes nothing), and a frame that fits no stage keeps the current one.
#pragma once

#include "victor/knowledge/task_knowledge.hpp"

namespace victor {

struct RobustMatch {
  int persistence = 2;  // frames a new stage must be seen for

  struct state_type {
    StageIndex current = 0;
    StageIndex candidate = -1;
    int seen = 0;
  };

  static bool consistent(const ObjectStates& environment, const ObjectStates& states) {
    for (std::size_t o = 0; o < environment.size(); ++o)
      if (states.known(o) && states[o] != environment[o]) return false;
    return true;
  }

  StageIndex match(const TaskKnowledge& k, const ObjectStates& states, state_type& st) const {
    const auto environment = [&](StageIndex i) -> const ObjectStates& {
      return i < StageIndex(k.stages.size()) ? k.stages[i].environment : k.goal;
    };
    const StageIndex last = StageIndex(k.stages.size());
    // Stay while the current stage is still consistent: unknowns never move the stage.
    if (consistent(environment(st.current), states)) {
      st.candidate = -1, st.seen = 0;
      return st.current;
    }
    // Otherwise the earliest consistent stage, proven only by known states; never ahead of that.
    StageIndex next = -1;
    for (StageIndex i = 0; i <= last && next < 0; ++i)
      if (consistent(environment(i), states)) next = i;
    if (next < 0) {
      st.candidate = -1, st.seen = 0;
      return st.current;
    }
    st.seen = next == st.candidate ? st.seen + 1 : 1;
    st.candidate = next;
    if (st.seen >= persistence) st.current = next, st.candidate = -1, st.seen = 0;
    return st.current;
  }
};

}  // namespace victor
