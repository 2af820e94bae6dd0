// The task table (see tasks.hpp).
#include "tasks.hpp"

#include <string>

#include "victor/error.hpp"

namespace victor::toyworld {

namespace {
using M = Motion;
TaskStage stage(StageKind k) {
  switch (k) {
    case StageKind::reach_block: return {k, "reach the blue block", {M::reach_block}};
    case StageKind::pick_block: return {k, "pick the blue block", {M::reach_block, M::lift_block}};
    case StageKind::move_block_to_drawer:
      return {k, "move the blue block to the drawer",
              {M::reach_block, M::lift_block, M::move_block_over_drawer, M::place_block_in_drawer}};
    case StageKind::open_drawer: return {k, "open the drawer", {M::reach_closed_drawer_holder, M::pull_drawer}};
    case StageKind::open_box: return {k, "open the box", {M::reach_box_holder_back, M::slide_box_forward}};
    case StageKind::open_light: return {k, "open the light", {M::push_button}};
  }
  return {};
}

// drawer, box, light, blue_block
WorldStates states(int drawer, int box, int light, int block) { return {{drawer, box, light, block}}; }

std::vector<TaskSpec> make_tasks() {
  using K = StageKind;
  const int c = state::closed, o = state::open, table = state::on_table, in_box = state::in_box;
  // The block starts in the (closed) box when a task opens the box and then picks it, so that the
  // first stage is needed; otherwise on the table. Objects a task does not mention start closed.
  const std::vector<std::pair<WorldStates, std::vector<K>>> rows = {
      {states(c, c, c, table), {K::reach_block}},
      {states(c, c, c, table), {K::pick_block}},
      {states(o, c, c, table), {K::move_block_to_drawer}},
      {states(c, c, c, table), {K::open_box}},
      {states(c, c, c, table), {K::open_drawer}},
      {states(c, c, c, table), {K::open_drawer, K::open_light}},
      {states(c, c, c, in_box), {K::open_box, K::pick_block}},
      {states(c, c, c, table), {K::open_drawer, K::move_block_to_drawer}},
      {states(c, c, c, table), {K::open_light, K::open_drawer, K::reach_block}},
      {states(c, c, c, in_box), {K::open_box, K::open_light, K::pick_block}},
      {states(c, c, c, table), {K::open_box, K::open_light, K::open_drawer, K::reach_block}},
  };
  std::vector<TaskSpec> out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    TaskSpec t{task_names[i], rows[i].first, {}};
    for (K k : rows[i].second) t.stages.push_back(stage(k));
    out.push_back(std::move(t));
  }
  return out;
}
}  // namespace

const std::vector<TaskSpec>& tasks() {
  static const std::vector<TaskSpec> table = make_tasks();
  return table;
}

int task_index(std::string_view name) {
  if (auto i = find_task(name)) return *i;
  std::string known;
  for (auto t : task_names) known += std::string(known.empty() ? "" : ", ") + "\"" + std::string(t) + "\"";
  throw schema_error("unknown task \"" + std::string(name) + "\"; known tasks: " + known);
}

const TaskSpec& task(int index) {
  if (index < 0 || index >= task_count)
    throw schema_error("task index " + std::to_string(index) + " out of range [0, " + std::to_string(task_count) + ")");
  return tasks()[index];
}

std::vector<Motion> task_motions(int index) {
  std::vector<Motion> out;
  for (const auto& s : task(index).stages) out.insert(out.end(), s.motions.begin(), s.motions.end());
  return out;
}

bool stage_goal(StageKind kind, const World& w) {
  switch (kind) {
    case StageKind::reach_block: return (w.block() - w.gripper()).norm() < geom::reached_distance;
    case StageKind::pick_block: return w.holding() && w.block().z >= geom::picked_height;
    case StageKind::move_block_to_drawer: return !w.holding() && w.block_support() == state::in_drawer;
    case StageKind::open_drawer: return w.states()[Object::drawer] == state::open;
    case StageKind::open_box: return w.states()[Object::box] == state::open;
    case StageKind::open_light: return w.light_on();
  }
  return false;
}

bool task_success(int index, const World& w) {
  for (const auto& s : task(index).stages)
    if (!stage_goal(s.kind, w)) return false;
  return true;
}

}  // namespace victor::toyworld
