// The toy world's renderer: a fixed oblique camera (or two, stacked), objects as shaded axis-aligned cuboids and
// discs, rasterised into a caller-owned RGB image with no allocation per frame; and the objects' image boxes.
// Edges are hard, at whole pixels. Rectangles blended by their pixel coverage, so that a sub-pixel move of the
// gripper shows, were tried for the learned progress's falls along the experts: the share of the experts' steps
// where it falls while the oracle's rises went from 17.9% to 17.0%, and victor's 11-task PPO success sum (3 seeds,
// video set 0) from 5.42 to 4.02 (issue 5's notes).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "victor/image.hpp"
#include "world.hpp"

namespace victor::toyworld {

struct Rgb {
  std::uint8_t r, g, b;
};

// One object's box in pixel coordinates, [x0, x1) x [y0, y1); `visible` is false when the object is
// hidden (the block wholly inside the drawer's cabinet or under the lid), where the box is where it
// would be seen. The gripper may cover a visible object.
struct PixelBox {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool visible = true;
};
using GroundTruthBoxes = std::array<PixelBox, object_count>;

// A frame's format for the rl example: `views` camera views of size x size pixels, stacked top to bottom.
struct FrameFormat {
  int size = 64;
  int views = 1;
};

class Renderer {
 public:
  static constexpr int max_views = 2;
  // Each view any size from 8x8 up; the scene is scaled to it (64x64 for small encoders, 224x224 for CLIP).
  // views 1: the front camera alone. 2: beyond the paper, a steeper camera's view below it, width x height
  // each, so the image is width x 2·height. From the front camera alone a move along its line of sight shows
  // only as the gripper's shadow moving; with both, where the gripper is in 3-D shows.
  // Throws victor::shape_error for a size or a number of views outside those.
  Renderer(int width, int height, int views = 1);
  explicit Renderer(FrameFormat f) : Renderer(f.size, f.size, f.views) {}

  int width() const { return width_; }
  int height() const { return height_; }  // of the whole image, every view
  int views() const { return height_ / view_height_; }
  std::size_t frame_bytes() const { return background_.pixels.size(); }

  // Writes width*height*3 bytes, row-major RGB; `out` must hold frame_bytes().
  void render(const World& world, std::span<std::uint8_t> out) const;
  void render(const World& world, Image& out) const;  // resizes `out` only when its size differs
  GroundTruthBoxes boxes(const World& world) const;  // in the front camera's view, the image's top

 private:
  struct Canvas;
  Canvas canvas(std::uint8_t* px, int view) const;  // view 0 the front camera, 1 the steeper one
  void draw_scene(const World& world, const Canvas& c) const;

  int width_, height_, view_height_;
  Image background_;  // wall, table and the static furniture, drawn once
};

}  // namespace victor::toyworld
