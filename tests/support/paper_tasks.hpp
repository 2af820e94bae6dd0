// The 11 simulated tasks of the paper's Tables 1, 2 and 8, with their stage and motion counts.
#pragma once

#include <cstddef>

#include "victor/knowledge/schema.hpp"

namespace victor::test {

struct PaperTask {
  const char* instruction;
  std::size_t stages, motions;
  bool drawer_open = false;  // "move the blue block to the drawer" starts with the drawer open
};

inline constexpr PaperTask paper_tasks[] = {
    {"reach the blue block", 1, 1},
    {"pick the blue block", 1, 2},
    {"move the blue block to the drawer", 1, 4, true},
    {"open the box", 1, 2},
    {"open the drawer", 1, 2},
    {"open the drawer then open the light", 2, 3},
    {"open the box then pick the blue block", 2, 4},
    {"open the drawer then move the blue block to the drawer", 2, 6},
    {"open the light then open the drawer then reach the blue block", 3, 4},
    {"open the box then open the light then pick the blue block", 3, 5},
    {"open the box then open the light then open the drawer then reach the blue block", 4, 6}};

// The task's initial states in the paper-sim schema: the defaults, with the drawer open where needed.
inline ObjectStates initial_states(const Schema& s, const PaperTask& t) {
  ObjectStates st = s.default_states();
  if (t.drawer_open) st[s.object_index("drawer")] = s.state_index(s.object_index("drawer"), "The drawer is open");
  return st;
}

}  // namespace victor::test
