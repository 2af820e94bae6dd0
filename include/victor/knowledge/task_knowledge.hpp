// TaskKnowledge: a task decomposed into stages, each with the environment it starts from and its
// motions, plus the goal environment (§4.1 and the appendix prompt's JSON format).
#pragma once

#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "victor/knowledge/schema.hpp"
#include "victor/observation.hpp"

namespace victor {

struct Stage {
  std::string name;             // e.g. "open the drawer"
  ObjectId interacted_object = 0;
  ObjectStates environment;     // every object's required state at the start of the stage
  std::vector<MotionId> motions;

  friend bool operator==(const Stage&, const Stage&) = default;
};

struct TaskKnowledge {
  std::shared_ptr<const Schema> schema;  // names every object, state and motion the indices refer to
  std::string instruction;
  std::vector<ObjectId> interact_objects;
  std::vector<Stage> stages;
  ObjectStates goal;  // the states after the last stage (DESIGN ambiguity 4)

  std::size_t stage_count() const { return stages.size(); }
  // Motions of all stages before `stage`: the "preceding motions" of the potential (DESIGN ambiguity 1).
  std::size_t motions_before(StageIndex stage) const {
    std::size_t n = 0;
    for (StageIndex i = 0; i < stage && i < StageIndex(stages.size()); ++i) n += stages[i].motions.size();
    return n;
  }
  std::size_t total_motions() const { return motions_before(StageIndex(stages.size())); }

  friend bool operator==(const TaskKnowledge& a, const TaskKnowledge& b) {
    const bool same_schema = a.schema == b.schema || (a.schema && b.schema && a.schema->name == b.schema->name);
    return same_schema && a.instruction == b.instruction && a.interact_objects == b.interact_objects &&
           a.stages == b.stages && a.goal == b.goal;
  }
};

}  // namespace victor
