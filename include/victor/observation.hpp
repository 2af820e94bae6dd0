// The plain value types that flow through one reward step (DESIGN "Data flow"): object states,
// detector boxes, an observation, the motion estimate, and the step's result.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "victor/error.hpp"
#include "victor/image.hpp"

namespace victor {

using ObjectId = int;   // index into Schema::objects
using StateId = int;    // index into ObjectSpec::states
using MotionId = int;   // index into Schema::motions
using StageIndex = int; // 0..#stages; #stages means the goal environment was reached

inline constexpr StateId unknown_state = -1;
inline constexpr std::size_t max_objects = 16;

// The state of every object of a schema, or unknown_state where no detection was made (§4.2).
// Fixed capacity so that it is a value that never allocates on the per-step path.
class ObjectStates {
 public:
  ObjectStates() { states_.fill(unknown_state); }
  explicit ObjectStates(std::size_t count) : ObjectStates() {
    if (count > max_objects) throw shape_error("ObjectStates: " + std::to_string(count) + " objects, at most " +
                                               std::to_string(max_objects) + " are supported");
    count_ = static_cast<std::uint8_t>(count);
  }
  std::size_t size() const { return count_; }
  StateId operator[](std::size_t object) const { return states_[object]; }
  StateId& operator[](std::size_t object) { return states_[object]; }
  bool known(std::size_t object) const { return states_[object] != unknown_state; }
  bool fully_known() const {
    for (std::size_t i = 0; i < count_; ++i)
      if (!known(i)) return false;
    return true;
  }
  friend bool operator==(const ObjectStates& a, const ObjectStates& b) {
    if (a.count_ != b.count_) return false;
    for (std::size_t i = 0; i < a.count_; ++i)
      if (a.states_[i] != b.states_[i]) return false;
    return true;
  }

 private:
  std::array<StateId, max_objects> states_{};
  std::uint8_t count_ = 0;
};

// An axis-aligned box in pixel coordinates of the frame, [x0, x1) × [y0, y1).
struct Box {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float width() const { return x1 - x0; }
  float height() const { return y1 - y0; }
};

// One box per schema object, as a language-conditioned detector D(o, c) gives them (§4.2);
// an object the detector did not find has present[c] == false.
struct ObjectBoxes {
  std::array<Box, max_objects> box{};
  std::array<bool, max_objects> present{};
  std::size_t count = 0;

  // Whether object c has a box to crop: found, and not empty.
  bool found(std::size_t c) const { return c < count && present[c] && box[c].width() > 0 && box[c].height() > 0; }
};

// Ground-truth motion annotation of a frame, for the oracle evaluator and for evaluation:
// the schema motion being performed and the fraction of it done, in [0, 1].
struct MotionAnnotation {
  MotionId motion = -1;
  float progress = 0;
};

// What the reward model sees at one environment step. Only `frame` is required by learned
// policies; the optional pointers carry ground truth for the oracle policies (the paper trains
// policies with a ground-truth detector, §5.1) and are left null otherwise.
struct Observation {
  ImageView frame;
  const ObjectStates* states = nullptr;      // ground-truth object states
  const ObjectBoxes* boxes = nullptr;        // detector output (ground-truth or any detector)
  const MotionAnnotation* motion = nullptr;  // oracle motion annotation
  bool task_success = false;                 // the environment's own success signal, when it has one
};

// The Motion Progress Evaluator's answer for one frame (§4.3, eqs. for motion*, confidence, progress).
// `motion` indexes the detected stage's motion list; `progress` is the fraction of that motion done,
// normally in [0, 1] (the paper's progress divided by lambda_m, see reward/potentials.hpp).
struct MotionEstimate {
  int motion = 0;
  float progress = 0;
  float confidence = 1;
};

// The result of one reward step.
struct StepInfo {
  float reward = 0;      // shaped reward (§4.4)
  float potential = 0;   // phi(o_t)
  StageIndex stage = 0;  // detected stage; #stages once the goal environment is reached
  int motion = 0;        // motion index within the stage
  float progress = 0;    // in-motion progress fraction
  float confidence = 1;  // the evaluator's confidence in `motion`
  bool success = false;  // goal environment reached or the environment reported success
};

}  // namespace victor
