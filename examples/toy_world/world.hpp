// The toy kinematic world: a table top with a gripper, a drawer, a box with a sliding lid, a light
// with a push button and a blue block (a stand-in for the CoppeliaSim scene of the paper's Appendix D).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "rng.hpp"
#include "vocabulary.hpp"

namespace victor::toyworld {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  friend Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  double max_abs() const;  // L-infinity norm
  double norm() const;
};

// An axis-aligned cuboid in world coordinates.
struct Cuboid {
  Vec3 lo, hi;
};

// World geometry, in table units: x left to right, y back (far from the camera) to front, z up.
namespace geom {
inline constexpr double step = 0.04;  // one discrete move
inline constexpr Vec3 gripper_lo{0.03, 0.05, 0.0}, gripper_hi{0.97, 0.95, 0.5};
inline constexpr double open_threshold = 0.7;  // drawer and lid: state "open" iff opening >= this
inline constexpr double closed_start_max = 0.1;  // reset draws a closed drawer or lid at an opening up to this

inline constexpr Cuboid cabinet{{0.05, 0.08, 0.0}, {0.40, 0.40, 0.24}};
inline constexpr double tray_x0 = 0.08, tray_x1 = 0.37, tray_depth = 0.28, tray_floor = 0.04, tray_wall = 0.20;
inline constexpr double drawer_travel = 0.24;  // the tray front moves from y = cabinet.hi.y by this much
inline constexpr double handle_x = 0.225, handle_z = 0.12;

inline constexpr Cuboid box_body{{0.58, 0.12, 0.0}, {0.88, 0.40, 0.16}};
inline constexpr double lid_thickness = 0.02, lid_travel = 0.26;
inline constexpr double holder_x = 0.73, holder_dy = 0.14, holder_z = 0.20;  // knob on the lid top
inline constexpr double holder_offset = 0.06;  // gripper stands this far behind/in front of the knob

inline constexpr Cuboid lamp{{0.44, 0.10, 0.0}, {0.54, 0.18, 0.20}};
inline constexpr Cuboid button_base{{0.455, 0.275, 0.0}, {0.525, 0.345, 0.03}};
inline constexpr double button_top = 0.06, button_x = 0.49, button_y = 0.31, button_reach = 0.04;

inline constexpr double block_half = 0.03;
inline constexpr double lift_height = 0.32;       // experts carry the block at this height
inline constexpr double picked_height = 0.25;     // "pick": block centre at least this high (Table 8)
inline constexpr double reached_distance = 0.05;  // "reach": gripper within this of the block centre
inline constexpr Cuboid free_table{{0.10, 0.70, 0.0}, {0.90, 0.92, 0.0}};  // where blocks rest on the table
}  // namespace geom

// A command: a continuous gripper displacement (clamped to one step per axis) and a gripper order.
enum class Grip : std::uint8_t { keep, open, close };
struct Command {
  Vec3 delta;
  Grip grip = Grip::keep;
};

// The discrete action set for policies.
enum class Action : int { move_x_pos, move_x_neg, move_y_pos, move_y_neg, move_z_pos, move_z_neg, open, close };
inline constexpr int action_count = 8;
Command command_of(Action a);

// Layout of World::state_vector (floats), for policies.
namespace sv {
inline constexpr int gripper = 0;       // 3: gripper x, y, z
inline constexpr int closed = 3;        // 1 if the gripper is closed
inline constexpr int held = 4;          // 1 if the block is held
inline constexpr int drawer = 5;        // drawer opening in [0, 1]
inline constexpr int lid = 6;           // lid opening in [0, 1]
inline constexpr int light = 7;         // 1 if the light is on
inline constexpr int block = 8;         // 3: block centre
inline constexpr int support = 11;      // 3: one-hot block state (in drawer, on table, in box)
inline constexpr int to_block = 14;     // 3: block centre - gripper
inline constexpr int to_handle = 17;    // 3: drawer handle - gripper
inline constexpr int to_holder = 20;    // 3: lid holder - gripper
inline constexpr int to_button = 23;    // 3: button top - gripper
inline constexpr int size = 26;
}  // namespace sv

class World {
 public:
  World() { reset(WorldStates{}, 0); }

  // Any combination of the schema's states is valid. A block "in the drawer" rests in the tray and is
  // hidden while the drawer is closed; "in the box" rests at the back of the box, hidden under a
  // closed lid. Continuous quantities (openings, block and gripper positions) are drawn from `seed`.
  // The gripper starts open, high and away from the objects (the prompt's "initially far").
  void reset(const WorldStates& states, std::uint64_t seed);

  // Kinematics of one step: the gripper moves; an engaged drawer or lid follows; a held block
  // moves with the gripper; closing around the block grasps it, opening releases it; the button
  // toggles the light when the gripper goes down through its top while over it.
  void apply(const Command& c);
  void step(Action a) { apply(command_of(a)); }
  // Puts the gripper (open, empty) anywhere in its workspace without touching anything, e.g. to
  // start arbitrary movements; a held block is released first.
  void teleport_gripper(Vec3 p);

  WorldStates states() const;
  void state_vector(std::span<float, sv::size> out) const;

  // Read-only scene.
  Vec3 gripper() const { return gripper_; }
  bool gripper_closed() const { return closed_; }
  bool holding() const { return holding_; }
  double drawer_opening() const { return drawer_; }
  double lid_opening() const { return lid_; }
  bool light_on() const { return light_; }
  Vec3 block() const;
  int block_support() const { return support_; }  // state::in_drawer / on_table / in_box
  bool button_down() const;                       // the gripper holds the button pressed

  // Geometry derived from the openings.
  double drawer_front() const { return geom::cabinet.hi.y + drawer_ * geom::drawer_travel; }
  double lid_back() const { return geom::box_body.lo.y + lid_ * geom::lid_travel; }
  Vec3 handle() const { return {geom::handle_x, drawer_front() + 0.015, geom::handle_z}; }
  Vec3 holder() const { return {geom::holder_x, lid_back() + geom::holder_dy, geom::holder_z}; }
  Vec3 button() const { return {geom::button_x, geom::button_y, geom::button_top}; }
  Cuboid tray() const;
  Cuboid lid() const;

  // Where a released block would come to rest, and whether it could be grasped now.
  bool block_accessible() const;
  bool over_drawer_tray(Vec3 p) const;  // p above the part of the open tray outside the cabinet
  bool over_box_opening(Vec3 p) const;  // p above the uncovered back of the box
  static bool over_free_table(Vec3 p);
  bool engaged_handle() const;
  bool engaged_holder_back() const;
  bool engaged_holder_front() const;

 private:
  void release_block();

  Vec3 gripper_;
  bool closed_ = false, holding_ = false, light_ = false;
  double drawer_ = 0, lid_ = 0;
  int support_ = state::on_table;
  Vec3 block_;            // block centre when it rests on the table, in the box, or is held
  double tray_x_ = 0;     // block position in the tray, relative to the tray front, when in the drawer
  double tray_dy_ = 0;
};

}  // namespace victor::toyworld
