// The 11 tasks of Tables 1, 2 and 8: initial object states, stage decomposition (Table 7) and
// success predicates (Table 8: reach by distance, pick by height, drawer/box by opening, light by on,
// placement by the block being in the drawer).
#pragma once

#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "victor/error.hpp"
#include "world.hpp"

namespace victor::toyworld {

// The stage templates of Table 7 used by the tasks.
enum class StageKind { reach_block, pick_block, move_block_to_drawer, open_drawer, open_box, open_light };

struct TaskStage {
  StageKind kind;
  std::string_view name;       // e.g. "open the drawer"
  std::vector<Motion> motions;  // Table 7, with the prompt's motion strings
};

struct TaskSpec {
  std::string_view name;     // exact string of the toy-world issue
  WorldStates initial;       // object states the task starts from
  std::vector<TaskStage> stages;
};

const std::vector<TaskSpec>& tasks();  // index = position in task_names
const TaskSpec& task(int index);       // throws victor::schema_error naming the known tasks
int task_index(std::string_view name); // same
std::vector<Motion> task_motions(int index);

// A stage's goal holds in the world; the task succeeds when every stage's goal holds at once.
bool stage_goal(StageKind kind, const World& w);
bool task_success(int index, const World& w);

// Where a world stands within a stage, read off its geometry: the stage's motion (Table 7) the robot
// is at and the fraction of it done, in [0, 1]. Experts annotate their own frames as they go; this
// annotates any state a policy reaches, so that the oracle VICtoR potential (what a perfect Motion
// Progress Evaluator would give) can score PPO's episodes.
std::pair<Motion, float> stage_motion_at(StageKind kind, const World& w);
// The position in the task's stages of its first stage whose goal does not hold; nullopt once every goal holds.
std::optional<std::size_t> first_unmet_stage(int index, const World& w);
// stage_motion_at within that stage.
std::optional<std::pair<Motion, float>> task_motion_at(int index, const World& w);

}  // namespace victor::toyworld
