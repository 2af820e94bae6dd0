// An oracle-annotated episode made from task knowledge alone: the object states and motion labels
// that a perfect demonstration of the task would carry, frame by frame. For demos and tests.
#pragma once

#include <vector>

#include "victor/knowledge/task_knowledge.hpp"
#include "victor/observation.hpp"

namespace victor::examples {

struct OracleFrame {
  ObjectStates states;
  MotionAnnotation motion;
  bool success = false;  // what the environment's success predicate says
};

// `frames_per_motion` frames per motion with progress rising to 1; the states switch to the next
// stage's environment after the stage's last motion, and the episode ends in the goal environment
// with the environment reporting success (reach and pick leave no trace in the object states).
inline std::vector<OracleFrame> oracle_episode(const TaskKnowledge& k, int frames_per_motion = 4) {
  std::vector<OracleFrame> frames;
  for (const auto& stage : k.stages)
    for (MotionId m : stage.motions)
      for (int f = 0; f < frames_per_motion; ++f)
        frames.push_back({stage.environment, {m, float(f + 1) / float(frames_per_motion)}});
  frames.push_back({k.goal, {-1, 0.0f}, true});
  return frames;
}

// Views of the frames as observations for a RewardModel (the frames must outlive them).
inline std::vector<Observation> observations(const std::vector<OracleFrame>& frames) {
  std::vector<Observation> obs(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    obs[i].states = &frames[i].states;
    obs[i].motion = &frames[i].motion;
    obs[i].task_success = frames[i].success;
  }
  return obs;
}

}  // namespace victor::examples
