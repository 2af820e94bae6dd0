// The task table (see tasks.hpp).
#include "tasks.hpp"

#include <algorithm>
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

namespace {

// 1 at the target, falling linearly to 0 at 0.8 (about the workspace's diagonal half-width).
float nearness(Vec3 at, Vec3 target) { return float(std::max(0.0, 1.0 - (at - target).norm() / 0.8)); }
float fraction(double x, double from, double to) { return float(std::clamp((x - from) / (to - from), 0.0, 1.0)); }

}  // namespace

std::pair<Motion, float> stage_motion_at(StageKind kind, const World& w) {
  using M = Motion;
  const double h = geom::block_half;
  const auto reach_block = std::pair{M::reach_block, nearness(w.gripper(), w.block())};
  switch (kind) {
    case StageKind::reach_block: return reach_block;
    case StageKind::pick_block:
      return w.holding() ? std::pair{M::lift_block, fraction(w.block().z, h, geom::picked_height)} : reach_block;
    case StageKind::move_block_to_drawer: {
      if (!w.holding()) return reach_block;
      // Lift to the carrying height (the experts' lift_height, within one move), carry over the open
      // tray, lower onto its floor.
      const double carry = geom::lift_height - geom::step;
      if (w.over_drawer_tray(w.gripper()))
        return {M::place_block_in_drawer, 1.f - fraction(w.block().z, geom::tray_floor + h, geom::lift_height)};
      if (w.block().z < carry) return {M::lift_block, fraction(w.block().z, h, carry)};
      const Cuboid tray = w.tray();
      const Vec3 over{(tray.lo.x + tray.hi.x) / 2, (geom::cabinet.hi.y + w.drawer_front()) / 2, w.gripper().z};
      return {M::move_block_over_drawer, nearness(w.gripper(), over)};
    }
    case StageKind::open_drawer:
      // Pulling once the handle is held or the drawer is past where a closed one may start.
      if (w.engaged_handle() || w.drawer_opening() > geom::closed_start_max)
        return {M::pull_drawer, fraction(w.drawer_opening(), 0, geom::open_threshold)};
      return {M::reach_closed_drawer_holder, nearness(w.gripper(), w.handle())};
    case StageKind::open_box:
      if (w.engaged_holder_back() || w.lid_opening() > geom::closed_start_max)
        return {M::slide_box_forward, fraction(w.lid_opening(), 0, geom::open_threshold)};
      return {M::reach_box_holder_back, nearness(w.gripper(), w.holder() - Vec3{0, geom::holder_offset, 0})};
    case StageKind::open_light: return {M::push_button, nearness(w.gripper(), w.button())};
  }
  return reach_block;
}

std::optional<std::size_t> first_unmet_stage(int index, const World& w) {
  const auto& stages = task(index).stages;
  for (std::size_t s = 0; s < stages.size(); ++s)
    if (!stage_goal(stages[s].kind, w)) return s;
  return std::nullopt;
}

std::optional<std::pair<Motion, float>> task_motion_at(int index, const World& w) {
  const auto s = first_unmet_stage(index, w);
  if (!s) return std::nullopt;
  return stage_motion_at(task(index).stages[*s].kind, w);
}

}  // namespace victor::toyworld
