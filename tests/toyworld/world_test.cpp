// The toy world's kinematic rules: reset, grasp and release, drawer and lid engagement, the button,
// object states and the state vector.
#include <catch2/catch.hpp>

#include "world.hpp"

using namespace victor::toyworld;

namespace {
WorldStates all_closed(int block = state::on_table) { return {{state::closed, state::closed, state::closed, block}}; }
// Drives the gripper to p with continuous commands (one step per axis per command).
void go(World& w, Vec3 p) {
  for (int i = 0; i < 200 && (p - w.gripper()).max_abs() > 1e-9; ++i) w.apply({p - w.gripper()});
}
}  // namespace

TEST_CASE("reset accepts every combination of schema states and reports them back", "[toyworld][world]") {
  for (int d = 0; d < 2; ++d)
    for (int b = 0; b < 2; ++b)
      for (int l = 0; l < 2; ++l)
        for (int k = 0; k < 3; ++k) {
          const WorldStates s{{d, b, l, k}};
          World w;
          w.reset(s, std::uint64_t(d * 100 + b * 10 + l + k * 1000));
          CHECK(w.states() == s);
          CHECK_FALSE(w.holding());
          CHECK_FALSE(w.gripper_closed());
          // A block in a closed drawer or under a closed lid is hidden and cannot be grasped.
          const bool hidden = (k == state::in_drawer && d == state::closed) || (k == state::in_box && b == state::closed);
          CHECK(w.block_accessible() == !hidden);
        }
}

TEST_CASE("reset is deterministic given the seed", "[toyworld][world]") {
  World a, b, c;
  a.reset(all_closed(), 7);
  b.reset(all_closed(), 7);
  c.reset(all_closed(), 8);
  CHECK((a.gripper() - b.gripper()).max_abs() == 0);
  CHECK((a.block() - b.block()).max_abs() == 0);
  CHECK((a.gripper() - c.gripper()).max_abs() > 0);
}

TEST_CASE("moves are clamped to one step per axis and to the workspace", "[toyworld][world]") {
  World w;
  w.reset(all_closed(), 1);
  const Vec3 g = w.gripper();
  w.apply({{1.0, -1.0, 0.01}});
  CHECK(w.gripper().x == Approx(g.x + geom::step));
  CHECK(w.gripper().y == Approx(g.y - geom::step));
  CHECK(w.gripper().z == Approx(g.z + 0.01));
  for (int i = 0; i < 100; ++i) w.step(Action::move_z_pos);
  CHECK(w.gripper().z == Approx(geom::gripper_hi.z));
}

TEST_CASE("closing around the block grasps it, the block follows, opening releases it", "[toyworld][world]") {
  World w;
  w.reset(all_closed(), 3);
  const Vec3 b = w.block();
  go(w, b + Vec3{0.1, 0, 0});
  w.step(Action::close);  // not around the block
  CHECK_FALSE(w.holding());
  w.step(Action::open);
  go(w, b);
  w.step(Action::close);
  REQUIRE(w.holding());
  go(w, b + Vec3{0, 0, 0.3});
  CHECK(w.block().z == Approx(b.z + 0.3));
  go(w, {0.5, 0.8, 0.3});
  w.step(Action::open);
  CHECK_FALSE(w.holding());
  CHECK(w.block_support() == state::on_table);
  CHECK(w.block().z == Approx(geom::block_half));  // dropped onto the table
  CHECK(w.block().x == Approx(0.5));
}

TEST_CASE("a block released over the open drawer is in the drawer and moves with it", "[toyworld][world]") {
  World w;
  w.reset({{state::open, state::closed, state::closed, state::on_table}}, 5);
  go(w, w.block());
  w.step(Action::close);
  REQUIRE(w.holding());
  const Vec3 over{geom::handle_x, w.drawer_front() - 0.1, 0.3};
  REQUIRE(w.over_drawer_tray(over));
  go(w, over);
  w.step(Action::open);
  CHECK(w.states()[Object::blue_block] == state::in_drawer);
  CHECK(w.block().z == Approx(geom::tray_floor + geom::block_half));
  // Push the drawer shut through its handle: the block goes in with it and is hidden.
  const double y0 = w.block().y;
  go(w, w.handle());
  w.step(Action::close);
  const double front0 = w.drawer_front();
  go(w, w.gripper() - Vec3{0, 0.3, 0});
  CHECK(w.drawer_opening() == 0);
  CHECK(w.block().y == Approx(y0 - (front0 - w.drawer_front())));
  CHECK_FALSE(w.block_accessible());
  CHECK(w.states()[Object::drawer] == state::closed);
}

TEST_CASE("the drawer follows only a closed gripper engaged at its handle", "[toyworld][world]") {
  World w;
  w.reset(all_closed(), 9);
  const double d0 = w.drawer_opening();
  go(w, w.handle());
  for (int i = 0; i < 3; ++i) w.step(Action::move_y_pos);  // open gripper: slides off the handle
  CHECK(w.drawer_opening() == d0);
  go(w, w.handle());
  w.step(Action::close);
  for (int i = 0; i < 10; ++i) w.step(Action::move_y_pos);
  CHECK(w.drawer_opening() == 1.0);
  CHECK(w.states()[Object::drawer] == state::open);
}

TEST_CASE("the lid slides forward from behind its holder and backward from in front", "[toyworld][world]") {
  World w;
  w.reset(all_closed(state::in_box), 11);
  REQUIRE_FALSE(w.block_accessible());
  const double l0 = w.lid_opening();
  go(w, w.holder() + Vec3{0, geom::holder_offset, 0});  // in front: pushing forward does nothing
  w.step(Action::move_y_pos);
  CHECK(w.lid_opening() == l0);
  go(w, w.holder() - Vec3{0, geom::holder_offset, 0});
  const double behind = w.lid_opening();
  w.step(Action::move_y_pos);
  const double l1 = w.lid_opening();
  CHECK(l1 == Approx(behind + geom::step / geom::lid_travel));
  w.step(Action::move_y_neg);  // behind: pulling back does nothing
  CHECK(w.lid_opening() == l1);
  go(w, w.holder() - Vec3{0, geom::holder_offset, 0});
  for (int i = 0; i < 8; ++i) w.step(Action::move_y_pos);
  CHECK(w.lid_opening() == 1.0);
  CHECK(w.states()[Object::box] == state::open);
  CHECK(w.block_accessible());
  go(w, w.gripper() + Vec3{0, 0, 0.2});  // lift clear before going round to the front
  go(w, w.holder() + Vec3{0, geom::holder_offset, 0});
  for (int i = 0; i < 10; ++i) w.step(Action::move_y_neg);
  CHECK(w.lid_opening() == 0.0);
}

TEST_CASE("the button toggles the light once per downward stroke through its top", "[toyworld][world]") {
  World w;
  w.reset(all_closed(), 13);
  go(w, w.button() + Vec3{0, 0, 0.06});
  CHECK_FALSE(w.light_on());
  go(w, w.button() - Vec3{0, 0, 0.04});
  CHECK(w.light_on());
  CHECK(w.button_down());
  w.step(Action::move_z_neg);  // staying down does not toggle again
  w.step(Action::move_x_pos);
  CHECK(w.light_on());
  go(w, w.button() + Vec3{0, 0, 0.06});
  go(w, w.button() - Vec3{0, 0, 0.04});
  CHECK_FALSE(w.light_on());
  go(w, w.button() + Vec3{0.2, 0, 0.06});  // going down beside the button does nothing
  go(w, w.button() + Vec3{0.2, 0, -0.05});
  CHECK_FALSE(w.light_on());
}

TEST_CASE("the state vector follows its documented layout", "[toyworld][world]") {
  World w;
  w.reset({{state::open, state::closed, state::open, state::in_drawer}}, 17);
  std::array<float, sv::size> v{};
  w.state_vector(v);
  CHECK(v[sv::gripper + 2] == Approx(w.gripper().z));
  CHECK(v[sv::drawer] == Approx(w.drawer_opening()));
  CHECK(v[sv::light] == 1);
  CHECK(v[sv::support + state::in_drawer] == 1);
  CHECK(v[sv::support + state::on_table] == 0);
  CHECK(v[sv::to_block + 1] == Approx(w.block().y - w.gripper().y));
  CHECK(v[sv::to_handle] == Approx(w.handle().x - w.gripper().x));
  CHECK(v[sv::to_button + 2] == Approx(w.button().z - w.gripper().z));
}
