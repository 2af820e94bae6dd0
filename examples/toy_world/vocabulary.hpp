// The toy world's vocabulary: objects, state descriptions, motions and tasks, spelled exactly as the
// paper's prompt (appendix "Prompts for Task Knowledge Generation") and the toy-world issue.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace victor::toyworld {

// Objects in the order of the prompt's "Possible Motions" list.
enum class Object : int { drawer, box, light, blue_block };
inline constexpr int object_count = 4;

inline constexpr std::array<std::string_view, object_count> object_names = {"drawer", "box", "light", "blue_block"};

// State ids per object, indices into state_descriptions[object].
namespace state {
inline constexpr int closed = 0, open = 1;                          // drawer, box, light ("open" = on)
inline constexpr int in_drawer = 0, on_table = 1, in_box = 2;       // blue_block
}  // namespace state

inline constexpr std::array<int, object_count> state_counts = {2, 2, 2, 3};
inline constexpr std::array<std::array<std::string_view, 3>, object_count> state_descriptions = {{
    {"The drawer is closed", "The drawer is open", ""},
    {"The box is closed", "The box is open", ""},
    {"The light is closed", "The light is open", ""},
    {"The blue block is in the drawer", "The blue block is on the table", "The blue block is in the box"},
}};

// The 15 motions of the prompt, in its order.
enum class Motion : int {
  reach_open_drawer_holder,    // "reach the open drawer holder top"
  push_drawer,                 // "push the drawer forward"
  reach_closed_drawer_holder,  // "reach the closed drawer holder top"
  pull_drawer,                 // "pull the drawer out"
  reach_box_holder_back,
  slide_box_forward,
  reach_box_holder_front,
  slide_box_backward,
  push_button,
  reach_block,
  lift_block,
  move_block_over_drawer,
  move_block_over_table,
  place_block_in_drawer,
  place_block_on_table,
};
inline constexpr int motion_count = 15;

inline constexpr std::array<std::string_view, motion_count> motion_descriptions = {
    "reach the open drawer holder top",
    "push the drawer forward",
    "reach the closed drawer holder top",
    "pull the drawer out",
    "reach the box holder back",
    "slide the box holder forward",
    "reach the box holder front",
    "slide the box holder backward",
    "reach and push down the button",
    "reach the blue block",
    "lift the grasped blue block",
    "move the blue block to the top of the drawer",
    "move the blue block to the top of the table",
    "place the blue block down to the drawer",
    "place the blue block down to the table",
};

inline constexpr std::array<Object, motion_count> motion_objects = {
    Object::drawer, Object::drawer, Object::drawer, Object::drawer, Object::box,        Object::box,
    Object::box,    Object::box,    Object::light,  Object::blue_block, Object::blue_block, Object::blue_block,
    Object::blue_block, Object::blue_block, Object::blue_block,
};

// The description of the negatives of the motion-contrastive loss (§4.3, l^n).
inline constexpr std::string_view arbitrary_movement = "arbitrary movement";

// The 11 tasks of Tables 1, 2 and 8, exact strings of the toy-world issue.
inline constexpr int task_count = 11;
inline constexpr std::array<std::string_view, task_count> task_names = {
    "reach the blue block",
    "pick the blue block",
    "move the blue block to the drawer",
    "open the box",
    "open the drawer",
    "open the drawer then open the light",
    "open the box then pick the blue block",
    "open the drawer then move the blue block to the drawer",
    "open the light then open the drawer then reach the blue block",
    "open the box then open the light then pick the blue block",
    "open the box then open the light then open the drawer then reach the blue block",
};

inline std::string_view name(Object o) { return object_names[int(o)]; }
inline std::string_view description(Motion m) { return motion_descriptions[int(m)]; }
inline Object object_of(Motion m) { return motion_objects[int(m)]; }
inline std::string_view state_description(Object o, int s) { return state_descriptions[int(o)][s]; }

inline std::optional<Motion> find_motion(std::string_view text) {
  for (int i = 0; i < motion_count; ++i)
    if (motion_descriptions[i] == text) return Motion(i);
  return std::nullopt;
}
inline std::optional<int> find_task(std::string_view text) {
  for (int i = 0; i < task_count; ++i)
    if (task_names[i] == text) return i;
  return std::nullopt;
}

// Every object's discrete state, indices into state_descriptions.
struct WorldStates {
  std::array<int, object_count> s{state::closed, state::closed, state::closed, state::on_table};
  int& operator[](Object o) { return s[int(o)]; }
  int operator[](Object o) const { return s[int(o)]; }
  friend bool operator==(const WorldStates&, const WorldStates&) = default;
};

// FNV-1a over every string above, so a dataset written by another vocabulary is recognised.
inline std::uint64_t vocabulary_hash() {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](std::string_view s) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;
  };
  for (auto s : object_names) mix(s);
  for (auto& row : state_descriptions)
    for (auto s : row) mix(s);
  for (auto s : motion_descriptions) mix(s);
  for (auto s : task_names) mix(s);
  return h;
}

}  // namespace victor::toyworld
