// Adapters from the toy world to victor's value types: its states, boxes and motions in a schema's
// indices (normally the built-in paper-sim schema), and a victor::Observation of the current frame.
#pragma once

#include <algorithm>
#include <array>
#include <optional>

#include "render.hpp"
#include "victor/knowledge/schema.hpp"
#include "victor/observation.hpp"
#include "world.hpp"

namespace victor::toyworld {

// Index maps from the toy world's vocabulary to a schema's, matched by name and state description.
class SchemaMap {
 public:
  // Throws victor::schema_error if the schema lacks a toy-world object, state or motion.
  explicit SchemaMap(const Schema& schema);

  std::size_t schema_object_count() const { return schema_objects_; }
  ObjectStates states(const WorldStates& s) const;
  // The inverse, e.g. to reset the world to a TaskKnowledge's initial environment; throws
  // victor::schema_error for an unknown state or a state the toy world does not have.
  WorldStates world_states(const ObjectStates& s) const;
  // Every object is present (a ground-truth detector finds hidden objects too; PixelBox::visible
  // tells which are seen). Objects of the schema that the toy world lacks are absent.
  ObjectBoxes boxes(const GroundTruthBoxes& b) const;
  MotionId motion(Motion m) const { return motions_[int(m)]; }
  // The inverse: nullopt for a schema motion the toy world does not have.
  std::optional<Motion> toy_motion(MotionId id) const {
    const auto it = std::find(motions_.begin(), motions_.end(), id);
    if (it == motions_.end()) return std::nullopt;
    return Motion(it - motions_.begin());
  }
  ObjectId object(Object o) const { return objects_[int(o)]; }

 private:
  std::size_t schema_objects_ = 0;
  std::array<ObjectId, object_count> objects_{};
  std::array<std::array<StateId, 3>, object_count> states_{};
  std::array<MotionId, motion_count> motions_{};
};

// Owns what an Observation points to: render, ground-truth states and boxes, optional oracle motion.
class Observer {
 public:
  // Frames of `views` views of width x height each (Renderer).
  Observer(const Schema& schema, int width, int height, int views = 1)
      : map_(schema), renderer_(width, height, views) {}

  // The observation of `w`, valid until the next call. `motion` is the oracle annotation (toy-world
  // motion and progress) when known; `success` is the environment's success signal.
  const Observation& observe(const World& w, bool success = false,
                             std::optional<std::pair<Motion, float>> motion = std::nullopt);
  // The same without rendering: no frame and no boxes, for rewards that read only the ground truth.
  const Observation& observe_states(const World& w, bool success = false,
                                    std::optional<std::pair<Motion, float>> motion = std::nullopt);

  const SchemaMap& map() const { return map_; }
  const Renderer& renderer() const { return renderer_; }

 private:
  SchemaMap map_;
  Renderer renderer_;
  Image frame_;
  ObjectStates states_;
  ObjectBoxes boxes_;
  MotionAnnotation motion_;
  Observation observation_;
};

}  // namespace victor::toyworld
