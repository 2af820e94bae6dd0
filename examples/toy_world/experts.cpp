// Scripted experts and rollouts (see experts.hpp).
#include "experts.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "victor/error.hpp"

namespace victor::toyworld {

namespace {
constexpr double at_tolerance = 0.02;  // "the gripper is at" a target, for preconditions and goals
constexpr double lifted = 0.28;        // the block is carried at least this high
using M = Motion;

double tray_mid_y(const World& w) {
  const double h = geom::block_half, f = w.drawer_front();
  return 0.5 * (std::max(geom::cabinet.hi.y + h, f - geom::tray_depth + 0.02 + h) + f - 0.02 - h);
}
Vec3 holder_back(const World& w) { return w.holder() - Vec3{0, geom::holder_offset, 0}; }
Vec3 holder_front(const World& w) { return w.holder() + Vec3{0, geom::holder_offset, 0}; }
bool at(const World& w, Vec3 p) { return (w.gripper() - p).max_abs() <= at_tolerance; }
int drawer_state(const World& w) { return w.states()[Object::drawer]; }
int box_state(const World& w) { return w.states()[Object::box]; }
bool carried(const World& w) { return w.holding() && w.block().z >= lifted; }

bool accessible(const WorldStates& s) {
  const int b = s[Object::blue_block];
  return b == state::on_table || (b == state::in_drawer && s[Object::drawer] == state::open) ||
         (b == state::in_box && s[Object::box] == state::open);
}

bool states_allow(Motion m, const WorldStates& s) {
  const bool drawer_open = s[Object::drawer] == state::open, box_open = s[Object::box] == state::open;
  switch (m) {
    case M::reach_open_drawer_holder:
    case M::push_drawer: return drawer_open;
    case M::reach_closed_drawer_holder:
    case M::pull_drawer: return !drawer_open;
    case M::reach_box_holder_back:
    case M::slide_box_forward: return !box_open;
    case M::reach_box_holder_front:
    case M::slide_box_backward: return box_open;
    case M::push_button: return true;
    case M::move_block_over_drawer:
    case M::place_block_in_drawer: return accessible(s) && drawer_open && s[Object::blue_block] != state::in_drawer;
    default: return accessible(s);
  }
}

// The motions that bring the gripper to where motion m starts.
std::vector<Motion> predecessors(Motion m) {
  switch (m) {
    case M::push_drawer: return {M::reach_open_drawer_holder};
    case M::pull_drawer: return {M::reach_closed_drawer_holder};
    case M::slide_box_forward: return {M::reach_box_holder_back};
    case M::slide_box_backward: return {M::reach_box_holder_front};
    case M::lift_block: return {M::reach_block};
    case M::move_block_over_drawer:
    case M::move_block_over_table: return {M::reach_block, M::lift_block};
    case M::place_block_in_drawer: return {M::reach_block, M::lift_block, M::move_block_over_drawer};
    case M::place_block_on_table: return {M::reach_block, M::lift_block, M::move_block_over_table};
    default: return {};
  }
}
}  // namespace

bool can_start(Motion m, const World& w) {
  const bool free = !w.holding();
  switch (m) {
    case M::reach_open_drawer_holder: return free && drawer_state(w) == state::open;
    case M::reach_closed_drawer_holder: return free && drawer_state(w) == state::closed;
    case M::push_drawer: return free && drawer_state(w) == state::open && at(w, w.handle());
    case M::pull_drawer: return free && drawer_state(w) == state::closed && at(w, w.handle());
    case M::reach_box_holder_back: return free && box_state(w) == state::closed;
    case M::reach_box_holder_front: return free && box_state(w) == state::open;
    case M::slide_box_forward: return free && box_state(w) == state::closed && at(w, holder_back(w));
    case M::slide_box_backward: return free && box_state(w) == state::open && at(w, holder_front(w));
    case M::push_button: return free;
    case M::reach_block: return free && w.block_accessible();
    case M::lift_block: return free && w.block_accessible() && at(w, w.block());
    case M::move_block_over_drawer: return carried(w) && drawer_state(w) == state::open;
    case M::move_block_over_table: return carried(w);
    case M::place_block_in_drawer: return w.holding() && drawer_state(w) == state::open && w.over_drawer_tray(w.gripper());
    case M::place_block_on_table: return w.holding() && World::over_free_table(w.gripper());
  }
  return false;
}

bool motion_done(Motion m, const World& start, const World& w) {
  switch (m) {
    case M::reach_open_drawer_holder:
    case M::reach_closed_drawer_holder: return at(w, w.handle()) && drawer_state(w) == drawer_state(start);
    case M::push_drawer: return w.drawer_opening() <= 0.05;
    case M::pull_drawer: return w.drawer_opening() >= 0.95;
    case M::reach_box_holder_back: return at(w, holder_back(w)) && box_state(w) == state::closed;
    case M::reach_box_holder_front: return at(w, holder_front(w)) && box_state(w) == state::open;
    case M::slide_box_forward: return w.lid_opening() >= 0.95;
    case M::slide_box_backward: return w.lid_opening() <= 0.05;
    case M::push_button: return w.light_on() != start.light_on() && !w.button_down();
    case M::reach_block: return !w.gripper_closed() && (w.gripper() - w.block()).max_abs() <= 0.015;
    case M::lift_block: return w.holding() && w.block().z >= 0.30;
    case M::move_block_over_drawer: return carried(w) && w.over_drawer_tray(w.gripper());
    case M::move_block_over_table: return carried(w) && World::over_free_table(w.gripper());
    case M::place_block_in_drawer: return !w.holding() && w.block_support() == state::in_drawer;
    case M::place_block_on_table:
      return !w.holding() && w.block_support() == state::on_table && w.block().z <= geom::block_half + 1e-9;
  }
  return false;
}

WorldStates random_states_for(Motion m, Rng& rng) {
  for (;;) {
    WorldStates s;
    for (int o = 0; o < object_count; ++o) s.s[o] = rng.below(state_counts[o]);
    if (states_allow(m, s)) return s;
  }
}

namespace {
// The last motion of each stage template of Table 7: where a stage, and the motion clip it ends, is done.
constexpr std::array<Motion, 7> stage_enders = {M::push_drawer,        M::pull_drawer,          M::slide_box_forward,
                                                 M::slide_box_backward, M::push_button,          M::place_block_in_drawer,
                                                 M::place_block_on_table};

// Random states from which `m` can start, the gripper anywhere in its workspace (which includes high and away, so
// that within a motion video only closing in on the target changes steadily, not merely the gripper's height),
// then `chain` run by its experts; nullopt when a motion of the chain fails or `m` cannot start after it.
std::optional<World> start_after(Motion m, std::span<const Motion> chain, Rng& rng) {
  World w;
  w.reset(random_states_for(m, rng), rng.next());
  const Vec3 lo = geom::gripper_lo, hi = geom::gripper_hi;
  w.teleport_gripper({rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y), rng.uniform(0.05, hi.z)});
  const Rollout r = run_motions(w, chain, rng.next());
  if (r.success && can_start(m, r.frames.back())) return r.frames.back();
  return std::nullopt;
}
}  // namespace

World random_start(Motion m, std::uint64_t seed) {
  Rng rng(seed);
  const auto chain = predecessors(m);
  for (int attempt = 0; attempt < 50; ++attempt)
    if (auto w = start_after(m, chain, rng)) return *w;
  throw error("random_start: no valid start found for \"" + std::string(description(m)) + "\"");
}

World handover_start(Motion m, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Motion> enders;
  for (Motion e : stage_enders)
    if (object_of(e) != object_of(m)) enders.push_back(e);
  for (int attempt = 0; attempt < 200; ++attempt) {
    const Motion e = enders[std::size_t(rng.below(int(enders.size())))];
    std::vector<Motion> chain = predecessors(e);
    chain.push_back(e);
    for (Motion p : predecessors(m)) chain.push_back(p);
    if (auto w = start_after(m, chain, rng)) return *w;
  }
  throw error("handover_start: no start found for \"" + std::string(description(m)) +
              "\" after another object's motion");
}

MotionExpert::MotionExpert(Motion m, std::uint64_t seed, ExpertNoise noise)
    : motion_(m), rng_(seed), noise_(noise), speed_(rng_.uniform(noise.speed_lo, noise.speed_hi)) {}

std::optional<Command> MotionExpert::approach(const World& w, Vec3 target, double tolerance, bool move_y) {
  Vec3 d = target - w.gripper();
  if (!move_y) d.y = 0;
  if (d.max_abs() <= tolerance) return std::nullopt;
  const double fade = std::min(1.0, d.norm() / 0.06);  // jitter fades near the target so it converges
  auto axis = [&](double v) { return std::clamp(v, -speed_, speed_) + rng_.normal(noise_.sigma) * fade; };
  return Command{{axis(d.x), move_y ? axis(d.y) : 0.0, axis(d.z)}};
}

std::optional<Command> MotionExpert::next(const World& w) {
  const Vec3 g = w.gripper();
  const double h = geom::block_half;
  auto advance = [&] {
    ++phase_;
    goal_set_ = false;
  };
  auto fixed = [&](Vec3 v) {  // a target chosen once, when its phase starts
    if (!goal_set_) goal_ = v, goal_set_ = true;
    return goal_;
  };
  auto release_first = [&]() -> std::optional<Command> {  // let go of a handle before moving away
    advance();
    if (w.gripper_closed()) return Command{{}, Grip::open};
    return std::nullopt;
  };
  auto grasp_first = [&]() -> std::optional<Command> {
    advance();
    if (!w.gripper_closed()) return Command{{}, Grip::close};
    return std::nullopt;
  };
  // Each case runs its phases in order: a phase returns a command, or falls through once done.
  for (int guard = 0; guard < 16; ++guard) {
    const int before = phase_;
    std::optional<Command> c;
    switch (motion_) {
      case M::reach_open_drawer_holder:
      case M::reach_closed_drawer_holder:
        if (phase_ == 0) c = release_first();
        else if (phase_ == 1) c = approach(w, w.handle() + Vec3{0, 0.05, 0.07}, 0.03);
        else if (phase_ == 2) c = approach(w, w.handle(), 0.008);
        else return std::nullopt;
        break;
      case M::push_drawer:
      case M::pull_drawer: {
        // Move by what the drawer still has to travel, so the goal is the opening, not a position.
        const double goal = geom::cabinet.hi.y + (motion_ == M::pull_drawer ? geom::drawer_travel : 0.0);
        if (phase_ == 0) c = grasp_first();
        else if (phase_ == 1) c = approach(w, {geom::handle_x, g.y + goal - w.drawer_front(), geom::handle_z}, 0.004);
        else return std::nullopt;
        break;
      }
      case M::reach_box_holder_back:
      case M::reach_box_holder_front: {
        const double side = motion_ == M::reach_box_holder_back ? -1 : 1;
        // Align in y above the knob, then descend without moving in y: any y motion once engaged
        // would slide the lid (and the target with it).
        if (phase_ == 0) c = release_first();
        else if (phase_ == 1) c = approach(w, w.holder() + Vec3{0, side * geom::holder_offset, 0.08}, 0.03);
        else if (phase_ == 2) c = approach(w, w.holder() + Vec3{0, side * geom::holder_offset, 0.08}, 0.006);
        else if (phase_ == 3) c = approach(w, w.holder() + Vec3{0, side * geom::holder_offset, 0}, 0.008, false);
        else return std::nullopt;
        break;
      }
      case M::slide_box_forward:
      case M::slide_box_backward: {
        const double goal = geom::box_body.lo.y + (motion_ == M::slide_box_forward ? geom::lid_travel : 0.0);
        if (phase_ == 0) c = approach(w, {geom::holder_x, g.y + goal - w.lid_back(), geom::holder_z}, 0.004);
        else return std::nullopt;
        break;
      }
      case M::push_button: {
        const Vec3 b = w.button();
        if (phase_ == 0) c = release_first();
        else if (phase_ == 1) c = approach(w, {b.x, b.y, 0.12}, 0.012);
        else if (phase_ == 2) c = approach(w, {b.x, b.y, 0.02}, 0.012);
        else if (phase_ == 3) c = approach(w, {b.x, b.y, 0.12}, 0.02);
        else return std::nullopt;
        break;
      }
      case M::reach_block:
        if (phase_ == 0) c = release_first();
        else if (phase_ == 1) c = approach(w, w.block() + Vec3{0, 0, 0.10}, 0.03);
        else if (phase_ == 2) c = approach(w, w.block(), 0.006);
        else return std::nullopt;
        break;
      case M::lift_block:
        if (phase_ == 0) c = grasp_first();
        else if (phase_ == 1) c = approach(w, fixed({g.x, g.y, geom::lift_height}), 0.015);
        else return std::nullopt;
        break;
      case M::move_block_over_drawer:
        if (phase_ == 0)
          c = approach(w, fixed({geom::handle_x + rng_.uniform(-0.03, 0.03), tray_mid_y(w) + rng_.uniform(-0.01, 0.01),
                                 geom::lift_height}),
                       0.01);
        else return std::nullopt;
        break;
      case M::move_block_over_table: {
        const auto& t = geom::free_table;
        if (phase_ == 0)
          c = approach(w, fixed({rng_.uniform(t.lo.x + 0.04, t.hi.x - 0.04), rng_.uniform(t.lo.y + 0.03, t.hi.y - 0.03),
                                 geom::lift_height}),
                       0.01);
        else return std::nullopt;
        break;
      }
      case M::place_block_in_drawer:
      case M::place_block_on_table: {
        const double floor = motion_ == M::place_block_in_drawer ? geom::tray_floor : 0.0;
        if (phase_ == 0) c = approach(w, fixed({g.x, g.y, floor + h}), 0.006);
        else if (phase_ == 1) c = (advance(), Command{{}, Grip::open});
        else if (phase_ == 2) c = approach(w, fixed({g.x, g.y, g.z + 0.08}), 0.02);
        else return std::nullopt;
        break;
      }
    }
    if (c) return c;
    if (phase_ == before) advance();
  }
  return std::nullopt;
}

Rollout run_motions(const World& start, std::span<const Motion> motions, std::uint64_t seed, ExpertNoise noise) {
  Rollout r;
  r.frames.push_back(start);
  r.motion.push_back(motions.empty() ? -1 : int(motions[0]));
  r.progress.push_back(0);
  Rng rng(seed);
  World w = start;
  for (Motion m : motions) {
    if (!can_start(m, w)) return r;
    MotionExpert expert(m, rng.next(), noise);
    const World before = w;
    const std::size_t first = r.frames.size();
    int n = 0;
    while (auto c = expert.next(w)) {
      if (++n > max_motion_steps) return r;
      w.apply(*c);
      r.frames.push_back(w);
      r.motion.push_back(int(m));
      r.progress.push_back(0);
    }
    for (int k = 0; k < n; ++k) r.progress[first + k] = float(k + 1) / float(n);
    if (!motion_done(m, before, w)) return r;
  }
  r.success = true;
  return r;
}

Rollout run_motion(const World& start, Motion m, std::uint64_t seed, ExpertNoise noise) {
  return run_motions(start, std::span<const Motion>(&m, 1), seed, noise);
}

Rollout run_task(int index, std::uint64_t seed, ExpertNoise noise) {
  Rng rng(seed);
  World w;
  w.reset(task(index).initial, rng.next());
  const auto motions = task_motions(index);
  Rollout r = run_motions(w, motions, rng.next(), noise);
  r.success = r.success && task_success(index, r.frames.back());
  return r;
}

Rollout run_arbitrary(std::uint64_t seed, int length) {
  Rng rng(seed);
  for (;;) {
    WorldStates s;
    for (int o = 0; o < object_count; ++o) s.s[o] = rng.below(state_counts[o]);
    World w;
    w.reset(s, rng.next());
    w.teleport_gripper({rng.uniform(0.05, 0.95), rng.uniform(0.1, 0.9), rng.uniform(0.05, 0.5)});
    const World start = w;
    Rollout r;
    r.frames.push_back(w);
    Vec3 v{rng.normal(0.02), rng.normal(0.02), rng.normal(0.02)};
    bool clean = true;
    for (int t = 0; t < length && clean; ++t) {
      v = {0.6 * v.x + rng.normal(0.025), 0.6 * v.y + rng.normal(0.025), 0.6 * v.z + rng.normal(0.025)};
      Grip grip = Grip::keep;
      if (rng.uniform() < 0.08) grip = w.gripper_closed() ? Grip::open : Grip::close;
      w.apply({v, grip});
      clean = !w.holding() && w.drawer_opening() == start.drawer_opening() && w.lid_opening() == start.lid_opening() &&
              w.light_on() == start.light_on() && w.block_support() == start.block_support();
      r.frames.push_back(w);
    }
    if (!clean) continue;
    r.motion.assign(r.frames.size(), -1);
    r.progress.assign(r.frames.size(), 0.f);
    r.success = true;
    return r;
  }
}

bool has_decoy(Motion m) {
  switch (m) {
    case M::push_drawer:
    case M::pull_drawer:
    case M::slide_box_forward:
    case M::slide_box_backward:
    case M::lift_block:
    case M::move_block_over_drawer:
    case M::move_block_over_table:
    case M::place_block_in_drawer:
    case M::place_block_on_table: return true;
    default: return false;
  }
}

Rollout run_decoy(const Rollout& video, Motion m, std::uint64_t seed) {
  if (!has_decoy(m))
    throw error("run_decoy: \"" + std::string(description(m)) + "\" moves no object, so it has no decoy");
  if (video.frames.empty()) throw error("run_decoy: the video of \"" + std::string(description(m)) + "\" has no frame");
  World w = video.frames.front();
  if (object_of(m) == Object::blue_block) {  // teleporting would drop a held block where it is, maybe in the tray
    WorldStates s = w.states();
    s[Object::blue_block] = state::on_table;
    w.reset(s, seed);
  }
  Rollout r;
  for (const World& f : video.frames) {
    w.teleport_gripper(f.gripper());
    r.frames.push_back(w);
  }
  r.motion.assign(r.frames.size(), -1);
  r.progress.assign(r.frames.size(), 0.f);
  r.success = true;
  return r;
}

std::vector<MisorderedCase> misordered_cases() {
  std::vector<MisorderedCase> out;
  for (int t = 0; t < task_count; ++t) {
    const auto& spec = task(t);
    for (int s = 1; s < int(spec.stages.size()); ++s) {
      World w;
      w.reset(spec.initial, 0);
      MisorderedCase c{t, s, {}};
      for (Motion m : spec.stages[s].motions) {
        const Rollout r = run_motion(w, m, 0);
        if (!r.success) break;
        c.motions.push_back(m);
        w = r.frames.back();
      }
      if (!c.motions.empty()) out.push_back(std::move(c));
    }
  }
  return out;
}

Rollout run_misordered(const MisorderedCase& c, std::uint64_t seed) {
  Rng rng(seed);
  World w;
  w.reset(task(c.task).initial, rng.next());
  return run_motions(w, c.motions, rng.next());
}

}  // namespace victor::toyworld
