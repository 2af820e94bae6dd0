// A training video for the learned components: its frames and its motion label (§4.3 trains on
// motion-level videos and arbitrary-movement videos), plus per-frame object states and boxes when known.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "victor/error.hpp"
#include "victor/image.hpp"
#include "victor/observation.hpp"
#include "victor/tensor.hpp"

namespace victor {

inline constexpr MotionId arbitrary_motion = -1;  // the label of an arbitrary-movement video

struct TrainingVideo {
  std::vector<ImageView> frames;
  MotionId motion = arbitrary_motion;
  // Beyond the paper: the motion an arbitrary-movement video imitates without doing it (a decoy: the gripper's
  // path of a placing, with nothing held). Its L_mcn negative l^{≠b} is then that motion's text, not a random one,
  // so the motion head learns that these frames are not that motion. arbitrary_motion: none, the paper's draw.
  MotionId mimics = arbitrary_motion;
  std::vector<ObjectStates> states;  // per frame, for the object-state classifier (may be empty)
  std::vector<ObjectBoxes> boxes;    // per frame, ground-truth detector output (may be empty)
};

// Checks `videos` against `text` (motion_text_table: one row per motion, l^n last) for a scorer that reads
// S(p, l^b) of each motion video: the table needs a motion row and every label must be one of its motions or
// arbitrary_motion. Returns the number of motions; `who` names the caller in the victor::shape_error.
inline int check_motion_labels(const Matrix& text, std::span<const TrainingVideo> videos, std::string_view who) {
  const int motions = int(text.rows()) - 1;
  if (motions < 1)
    throw shape_error(std::string(who) + ": the text table needs a motion row and l^n, got " +
                      std::to_string(text.rows()) + " rows");
  for (std::size_t v = 0; v < videos.size(); ++v)
    if (videos[v].motion != arbitrary_motion && (videos[v].motion < 0 || videos[v].motion >= motions))
      throw shape_error(std::string(who) + ": video " + std::to_string(v) + " has motion " +
                        std::to_string(videos[v].motion) + ", not a row of the text table (0.." +
                        std::to_string(motions - 1) + ")");
  return motions;
}

}  // namespace victor
