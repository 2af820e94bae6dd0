// Toy world to victor value types (see observation.hpp).
#include "observation.hpp"

#include <algorithm>
#include <string>

#include "victor/error.hpp"

namespace victor::toyworld {

SchemaMap::SchemaMap(const Schema& schema) : schema_objects_(schema.objects.size()) {
  for (int o = 0; o < object_count; ++o) {
    objects_[o] = schema.object_index(object_names[o], "toy world object");
    for (int s = 0; s < state_counts[o]; ++s)
      states_[o][s] = schema.state_index(objects_[o], state_descriptions[o][s], "toy world state");
  }
  for (int m = 0; m < motion_count; ++m) motions_[m] = schema.motion_index(motion_descriptions[m], "toy world motion");
}

ObjectStates SchemaMap::states(const WorldStates& s) const {
  ObjectStates out(schema_objects_);
  for (int o = 0; o < object_count; ++o) out[std::size_t(objects_[o])] = states_[o][s.s[o]];
  return out;
}

WorldStates SchemaMap::world_states(const ObjectStates& s) const {
  if (s.size() != schema_objects_)
    throw schema_error("object states: " + std::to_string(s.size()) + " objects, the schema has " +
                       std::to_string(schema_objects_));
  WorldStates out;
  for (int o = 0; o < object_count; ++o) {
    const StateId id = s[std::size_t(objects_[o])];
    const auto* end = states_[o].data() + state_counts[o];
    const auto* it = std::find(states_[o].data(), end, id);
    if (it == end)
      throw schema_error("object states: state " + std::to_string(id) + " of \"" + std::string(object_names[o]) +
                         "\" is not a toy-world state");
    out.s[o] = int(it - states_[o].data());
  }
  return out;
}

ObjectBoxes SchemaMap::boxes(const GroundTruthBoxes& b) const {
  ObjectBoxes out;
  out.count = schema_objects_;
  for (int o = 0; o < object_count; ++o) {
    const auto i = std::size_t(objects_[o]);
    out.box[i] = Box{b[o].x0, b[o].y0, b[o].x1, b[o].y1};
    out.present[i] = true;
  }
  return out;
}

const Observation& Observer::observe(const World& w, bool success, std::optional<std::pair<Motion, float>> motion) {
  observe_states(w, success, motion);
  renderer_.render(w, frame_);
  boxes_ = map_.boxes(renderer_.boxes(w));
  observation_.frame = frame_.view();
  observation_.boxes = &boxes_;
  return observation_;
}

const Observation& Observer::observe_states(const World& w, bool success, std::optional<std::pair<Motion, float>> motion) {
  states_ = map_.states(w.states());
  observation_ = Observation{};
  observation_.states = &states_;
  observation_.task_success = success;
  if (motion) {
    motion_ = {map_.motion(motion->first), motion->second};
    observation_.motion = &motion_;
  }
  return observation_;
}

}  // namespace victor::toyworld
