// A training video for the learned components: its frames and its motion label (§4.3 trains on
// motion-level videos and arbitrary-movement videos), plus per-frame object states and boxes when known.
#pragma once

#include <vector>

#include "victor/image.hpp"
#include "victor/observation.hpp"

namespace victor {

inline constexpr MotionId arbitrary_motion = -1;  // the label of an arbitrary-movement video

struct TrainingVideo {
  std::vector<ImageView> frames;
  MotionId motion = arbitrary_motion;
  std::vector<ObjectStates> states;  // per frame, for the object-state classifier (may be empty)
  std::vector<ObjectBoxes> boxes;    // per frame, ground-truth detector output (may be empty)
};

}  // namespace victor
