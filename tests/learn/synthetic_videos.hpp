// Test helper: a tiny synthetic world for learning tests. A red square moves right, left, down or up,
// each along its own band of a noisy grey 16x16 frame (four motions), or jitters (arbitrary movement); a
// lamp (off/on) and a door (closed/open) are drawn with ground-truth boxes and states for the classifier.
// With `shared_band`, right and left run along the same band: only the direction tells them apart.
#pragma once

#include <memory>
#include <vector>

#include "victor/knowledge/schema.hpp"
#include "victor/motion/training_video.hpp"
#include "victor/nn/random.hpp"

namespace victor::test {

inline std::shared_ptr<const Schema> synthetic_schema() {
  auto s = std::make_shared<Schema>();
  s->name = "synthetic";
  s->motions = {"move the square right", "move the square left", "move the square down", "move the square up"};
  s->objects.push_back({"lamp", {"The lamp is off", "The lamp is on"}, {0, 1, 2, 3}, 0});
  s->objects.push_back({"door", {"The door is closed", "The door is open"}, {}, 0});
  s->motion_object = {0, 0, 0, 0};
  return s;
}

// Owns the frames; `videos` views into them (keep the SyntheticVideos alive and unmoved).
struct SyntheticVideos {
  static constexpr int size = 16, length = 10;
  std::vector<std::unique_ptr<Image>> images;
  std::vector<TrainingVideo> motion, arbitrary;

  Image& frame(nn::Rng& rng, double x, double y, bool lamp_on, bool door_open, ObjectBoxes& boxes) {
    auto im = std::make_unique<Image>(size, size);
    for (auto& p : im->pixels) p = std::uint8_t(100 + rng.index(40));
    auto fill = [&](int x0, int y0, int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
      for (int yy = std::max(0, y0); yy < std::min(size, y0 + h); ++yy)
        for (int xx = std::max(0, x0); xx < std::min(size, x0 + w); ++xx) {
          std::uint8_t* px = im->pixel(xx, yy);
          px[0] = r, px[1] = g, px[2] = b;
        }
    };
    fill(0, 0, 3, 3, lamp_on ? 250 : 40, lamp_on ? 230 : 40, lamp_on ? 60 : 40);
    fill(13, 0, door_open ? 1 : 3, 4, 90, 50, 20);
    fill(int(std::lround(x)), int(std::lround(y)), 3, 3, 230, 20, 20);
    boxes.count = 2;
    boxes.box[0] = {0, 0, 3, 3};
    boxes.box[1] = {12, 0, 16, 4};
    boxes.present[0] = boxes.present[1] = true;
    images.push_back(std::move(im));
    return *images.back();
  }

  TrainingVideo video(nn::Rng& rng, MotionId motion, bool shared_band) {
    TrainingVideo v;
    v.motion = motion;
    const bool lamp = rng.uniform() < 0.5, door = rng.uniform() < 0.5;
    // Each motion runs along its own band of the frame, so a single frame shows which motion it is.
    const double a = rng.uniform(0, 1), c = rng.uniform(0, 1.5);
    for (int t = 0; t < length; ++t) {
      const double s = a + 7.0 * t / (length - 1);
      double x = 0, y = 0;
      switch (motion) {
        case 0: x = 4 + s, y = 1 + c; break;
        case 1: x = 12 - s, y = (shared_band ? 1 : 11.5) + c; break;
        case 2: x = 0.5 + c, y = 4 + s; break;
        case 3: x = 11.5 + c, y = 12 - s; break;
        default: x = 6 + 2 * c + rng.uniform(-1.5, 1.5), y = 6 + 2 * a + rng.uniform(-1.5, 1.5);
      }
      ObjectBoxes boxes;
      v.frames.push_back(frame(rng, x, y, lamp, door, boxes).view());
      ObjectStates st(2);
      st[0] = lamp, st[1] = door;
      v.states.push_back(st);
      v.boxes.push_back(boxes);
    }
    return v;
  }

  SyntheticVideos(std::uint64_t seed, int per_motion, int arbitrary_count, bool shared_band = false) {
    nn::Rng rng(seed);
    for (int i = 0; i < per_motion; ++i)
      for (MotionId m = 0; m < 4; ++m) motion.push_back(video(rng, m, shared_band));
    for (int i = 0; i < arbitrary_count; ++i) arbitrary.push_back(video(rng, arbitrary_motion, shared_band));
  }
};

}  // namespace victor::test
