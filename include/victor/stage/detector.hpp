// Detectors: a language-conditioned detector D(o, c) gives one box per schema object (§4.2). The toy world
// uses the ground-truth boxes; users implement Detector for MDETR or Grounding DINO outputs.
#pragma once

#include "victor/observation.hpp"

namespace victor {

// Fills `boxes` with one entry per schema object (present[c] false when object c was not found).
// Const and thread-safe, like the encoders.
template <class D>
concept Detector = requires(const D& d, const Observation& o, ObjectBoxes& boxes) { d.detect(o, boxes); };

// The boxes carried by the observation (the paper trains policies with a ground-truth detector, §5.1);
// an observation without boxes has every object missing.
struct GroundTruthDetector {
  void detect(const Observation& o, ObjectBoxes& boxes) const {
    if (o.boxes) boxes = *o.boxes;
    else boxes = ObjectBoxes{};
  }
};

}  // namespace victor
