// The toy world's kinematic rules (see world.hpp).
#include "world.hpp"

#include <algorithm>
#include <cmath>

namespace victor::toyworld {

double Vec3::max_abs() const { return std::max({std::abs(x), std::abs(y), std::abs(z)}); }
double Vec3::norm() const { return std::sqrt(x * x + y * y + z * z); }

Command command_of(Action a) {
  const double s = geom::step;
  switch (a) {
    case Action::move_x_pos: return {{s, 0, 0}};
    case Action::move_x_neg: return {{-s, 0, 0}};
    case Action::move_y_pos: return {{0, s, 0}};
    case Action::move_y_neg: return {{0, -s, 0}};
    case Action::move_z_pos: return {{0, 0, s}};
    case Action::move_z_neg: return {{0, 0, -s}};
    case Action::open: return {{}, Grip::open};
    case Action::close: return {{}, Grip::close};
  }
  return {};
}

namespace {
bool within(double v, double lo, double hi) { return v >= lo && v <= hi; }
bool inside_xy(Vec3 p, const Cuboid& c) { return within(p.x, c.lo.x, c.hi.x) && within(p.y, c.lo.y, c.hi.y); }
}  // namespace

void World::reset(const WorldStates& states, std::uint64_t seed) {
  Rng rng(seed);
  auto opening = [&](int s) { return s == state::open ? rng.uniform(0.85, 1.0) : rng.uniform(0.0, geom::closed_start_max); };
  drawer_ = opening(states[Object::drawer]);
  lid_ = opening(states[Object::box]);
  light_ = states[Object::light] == state::open;
  support_ = states[Object::blue_block];
  const double h = geom::block_half;
  if (support_ == state::in_drawer) {
    tray_x_ = rng.uniform(geom::tray_x0 + 0.04 + h, geom::tray_x1 - 0.04 - h);
    tray_dy_ = -rng.uniform(0.08, 0.13);
  } else if (support_ == state::in_box) {
    block_ = {rng.uniform(0.64, 0.82), rng.uniform(0.175, 0.22), 0.02 + h};  // wholly under a closed lid
  } else {
    const auto& t = geom::free_table;
    block_ = {rng.uniform(t.lo.x, t.hi.x), rng.uniform(t.lo.y, t.hi.y), h};
  }
  gripper_ = {rng.uniform(0.15, 0.85), rng.uniform(0.45, 0.9), rng.uniform(0.38, 0.48)};
  closed_ = holding_ = false;
}

Vec3 World::block() const {
  if (support_ == state::in_drawer && !holding_)
    return {tray_x_, drawer_front() + tray_dy_, geom::tray_floor + geom::block_half};
  return block_;
}

Cuboid World::tray() const {
  const double f = drawer_front();
  return {{geom::tray_x0, f - geom::tray_depth, 0.02}, {geom::tray_x1, f, geom::tray_wall}};
}

Cuboid World::lid() const {
  const double b = lid_back(), depth = geom::box_body.hi.y - geom::box_body.lo.y;
  return {{geom::box_body.lo.x, b, geom::box_body.hi.z}, {geom::box_body.hi.x, b + depth, geom::box_body.hi.z + geom::lid_thickness}};
}

bool World::button_down() const {
  const Vec3 d = gripper_ - button();
  return std::abs(d.x) < geom::button_reach && std::abs(d.y) < geom::button_reach && d.z < 0;
}

bool World::over_drawer_tray(Vec3 p) const {
  const double h = geom::block_half, f = drawer_front();
  const double y0 = std::max(geom::cabinet.hi.y + h, f - geom::tray_depth + 0.02 + h);
  return within(p.x, geom::tray_x0 + 0.02 + h, geom::tray_x1 - 0.02 - h) && within(p.y, y0, f - 0.02 - h);
}

bool World::over_box_opening(Vec3 p) const {
  const double h = geom::block_half;
  const auto& b = geom::box_body;
  return within(p.x, b.lo.x + 0.02 + h, b.hi.x - 0.02 - h) &&
         within(p.y, b.lo.y + 0.02 + h, std::min(b.hi.y - 0.02, lid_back()) - h);
}

bool World::over_free_table(Vec3 p) { return inside_xy(p, geom::free_table); }

bool World::block_accessible() const {
  const Vec3 b = block();
  if (support_ == state::in_drawer) return b.y - geom::block_half >= geom::cabinet.hi.y;
  if (support_ == state::in_box) return b.y + geom::block_half <= lid_back();
  return true;
}

// The engagement and grasp windows are wider than one discrete move (geom::step) on every axis, so a
// policy moving in steps always has a cell inside them.
bool World::engaged_handle() const {
  const Vec3 d = gripper_ - handle();
  return closed_ && !holding_ && std::abs(d.x) < 0.06 && std::abs(d.y) < 0.05 && std::abs(d.z) < 0.05;
}

bool World::engaged_holder_back() const {
  const Vec3 d = gripper_ - holder();
  return !holding_ && std::abs(d.x) < 0.06 && std::abs(d.z) < 0.05 && within(d.y, -0.10, -0.02);
}

bool World::engaged_holder_front() const {
  const Vec3 d = gripper_ - holder();
  return !holding_ && std::abs(d.x) < 0.06 && std::abs(d.z) < 0.05 && within(d.y, 0.02, 0.10);
}

void World::apply(const Command& c) {
  const bool handle = engaged_handle(), back = engaged_holder_back(), front = engaged_holder_front();
  const bool was_over_button = std::abs(gripper_.x - geom::button_x) < geom::button_reach &&
                               std::abs(gripper_.y - geom::button_y) < geom::button_reach;
  const Vec3 old = gripper_;
  auto move = [](double p, double d, double lo, double hi) {
    return std::clamp(p + std::clamp(d, -geom::step, geom::step), lo, hi);
  };
  const double z_lo = holding_ ? geom::block_half : geom::gripper_lo.z;
  gripper_ = {move(old.x, c.delta.x, geom::gripper_lo.x, geom::gripper_hi.x),
              move(old.y, c.delta.y, geom::gripper_lo.y, geom::gripper_hi.y),
              move(old.z, c.delta.z, z_lo, geom::gripper_hi.z)};
  const double dy = gripper_.y - old.y;
  if (handle) drawer_ = std::clamp(drawer_ + dy / geom::drawer_travel, 0.0, 1.0);
  if ((back && dy > 0) || (front && dy < 0)) lid_ = std::clamp(lid_ + dy / geom::lid_travel, 0.0, 1.0);
  // Edge-triggered: only the stroke that crosses the button top toggles the light.
  if (was_over_button && old.z >= geom::button_top && gripper_.z < geom::button_top && button_down()) light_ = !light_;

  if (c.grip == Grip::close && !closed_) {
    closed_ = true;
    const Vec3 d = gripper_ - block();
    if (!holding_ && block_accessible() && std::abs(d.x) < 0.035 && std::abs(d.y) < 0.035 && std::abs(d.z) < 0.035) {
      block_ = block();
      holding_ = true;
    }
  } else if (c.grip == Grip::open && closed_) {
    closed_ = false;
    if (holding_) release_block();
  }
  if (holding_) block_ = gripper_;
}

void World::release_block() {
  holding_ = false;
  const Vec3 p = gripper_;
  const double h = geom::block_half;
  if (over_drawer_tray(p)) {
    support_ = state::in_drawer;
    tray_x_ = p.x;
    tray_dy_ = p.y - drawer_front();
    return;
  }
  if (over_box_opening(p)) {
    support_ = state::in_box;
    block_ = {p.x, p.y, 0.02 + h};
    return;
  }
  // Anywhere else the block drops onto whatever is below it; all of these count as "on the table".
  support_ = state::on_table;
  double rest = 0;
  if (inside_xy(p, geom::cabinet)) rest = geom::cabinet.hi.z;
  else if (inside_xy(p, tray())) rest = geom::tray_wall;
  else if (inside_xy(p, lid())) rest = lid().hi.z;
  else if (inside_xy(p, geom::box_body)) rest = geom::box_body.hi.z;
  else if (inside_xy(p, geom::lamp)) rest = geom::lamp.hi.z;
  else if (inside_xy(p, geom::button_base)) rest = geom::button_top;
  block_ = {p.x, p.y, rest + h};
}

void World::teleport_gripper(Vec3 p) {
  if (holding_) release_block();
  closed_ = false;
  gripper_ = {std::clamp(p.x, geom::gripper_lo.x, geom::gripper_hi.x), std::clamp(p.y, geom::gripper_lo.y, geom::gripper_hi.y),
              std::clamp(p.z, geom::gripper_lo.z, geom::gripper_hi.z)};
}

WorldStates World::states() const {
  WorldStates s;
  s[Object::drawer] = drawer_ >= geom::open_threshold ? state::open : state::closed;
  s[Object::box] = lid_ >= geom::open_threshold ? state::open : state::closed;
  s[Object::light] = light_ ? state::open : state::closed;
  s[Object::blue_block] = support_;
  return s;
}

void World::state_vector(std::span<float, sv::size> out) const {
  auto put = [&](int at, Vec3 v) {
    out[at] = float(v.x);
    out[at + 1] = float(v.y);
    out[at + 2] = float(v.z);
  };
  const Vec3 b = block();
  put(sv::gripper, gripper_);
  out[sv::closed] = closed_;
  out[sv::held] = holding_;
  out[sv::drawer] = float(drawer_);
  out[sv::lid] = float(lid_);
  out[sv::light] = light_;
  put(sv::block, b);
  for (int i = 0; i < 3; ++i) out[sv::support + i] = support_ == i;
  put(sv::to_block, b - gripper_);
  put(sv::to_handle, handle() - gripper_);
  put(sv::to_holder, holder() - gripper_);
  put(sv::to_button, button() - gripper_);
}

}  // namespace victor::toyworld
