// Crops: the pixels inside a box, resized by bilinear sampling at pixel centres, as normalised floats
// (what the object-state classifier sees, §4.2; the pixel encoder downsamples whole frames the same way).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "victor/error.hpp"
#include "victor/image.hpp"
#include "victor/observation.hpp"

namespace victor {

// Writes out_w x out_h x 3 values, pixel/255 - 0.5, interleaved RGB, row-major, into `dst`. The region is in
// source pixel coordinates; sample (u, v) of the output lies at x0 + (u + 0.5)·(x1 - x0)/out_w (pixel centres,
// as PIL and torch's align_corners=False do), clamped to the image. Shrinking by exactly 2 averages 2x2 blocks.
// Grey images are replicated to RGB; a 4th channel is ignored.
template <class T>
void crop_resize(const ImageView& image, const Box& region, int out_w, int out_h, T* dst) {
  if (image.empty()) throw shape_error("crop: empty image");
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    throw shape_error("crop: images must have 1, 3 or 4 channels, got " + std::to_string(image.channels));
  if (out_w <= 0 || out_h <= 0) throw shape_error("crop: output size must be positive");
  if (!(region.width() > 0 && region.height() > 0))
    throw shape_error("crop: empty box [" + std::to_string(region.x0) + ", " + std::to_string(region.x1) + ") x [" +
                      std::to_string(region.y0) + ", " + std::to_string(region.y1) + ")");
  const float sx = region.width() / float(out_w), sy = region.height() / float(out_h);
  const int c_step = image.channels == 1 ? 0 : 1;
  for (int v = 0; v < out_h; ++v) {
    const float y = std::clamp(region.y0 + (float(v) + 0.5f) * sy - 0.5f, 0.0f, float(image.height - 1));
    const int y0 = int(y), y1 = std::min(y0 + 1, image.height - 1);
    const float fy = y - float(y0);
    for (int u = 0; u < out_w; ++u) {
      const float x = std::clamp(region.x0 + (float(u) + 0.5f) * sx - 0.5f, 0.0f, float(image.width - 1));
      const int x0 = int(x), x1 = std::min(x0 + 1, image.width - 1);
      const float fx = x - float(x0);
      const std::uint8_t *a = image.pixel(x0, y0), *b = image.pixel(x1, y0), *c = image.pixel(x0, y1),
                         *d = image.pixel(x1, y1);
      for (int ch = 0; ch < 3; ++ch) {
        const int k = ch * c_step;
        const float top = float(a[k]) + fx * (float(b[k]) - float(a[k]));
        const float bottom = float(c[k]) + fx * (float(d[k]) - float(c[k]));
        *dst++ = T((top + fy * (bottom - top)) * (1.0f / 255.0f) - 0.5f);
      }
    }
  }
}

inline Box whole_image(const ImageView& image) { return {0, 0, float(image.width), float(image.height)}; }

// The box grown by `margin` times its size on every side (context around a small object), clipped to the image.
inline Box with_margin(const Box& b, float margin, const ImageView& image) {
  const float mx = margin * b.width(), my = margin * b.height();
  return {std::max(0.0f, b.x0 - mx), std::max(0.0f, b.y0 - my), std::min(float(image.width), b.x1 + mx),
          std::min(float(image.height), b.y1 + my)};
}

}  // namespace victor
