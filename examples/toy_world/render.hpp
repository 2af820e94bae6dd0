// The toy world's renderer: a fixed oblique camera, objects as shaded axis-aligned cuboids and discs,
// rasterised into a caller-owned RGB image with no allocation per frame; and the objects' image boxes.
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

class Renderer {
 public:
  // Any size from 8x8 up; the scene is scaled to it (64x64 for small encoders, 224x224 for CLIP).
  Renderer(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t frame_bytes() const { return background_.pixels.size(); }

  // Writes width*height*3 bytes, row-major RGB; `out` must hold frame_bytes().
  void render(const World& world, std::span<std::uint8_t> out) const;
  void render(const World& world, Image& out) const;  // resizes `out` only when its size differs
  GroundTruthBoxes boxes(const World& world) const;

 private:
  struct Canvas;
  void draw_scene(const World& world, Canvas& c) const;

  int width_, height_;
  Image background_;  // wall, table and the static furniture, drawn once
};

}  // namespace victor::toyworld
