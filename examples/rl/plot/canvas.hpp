// An RGB drawing surface for figures: anti-aliased lines and fills by supersampling, bitmap text
// (horizontal or rotated for axis labels), written as PNG through stb_image_write.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <stb/stb_image_write.h>

#include "victor/error.hpp"
#include "bitmap_font.hpp"

namespace victor::rl::plot {

struct Color {
  float r = 0, g = 0, b = 0;
};

inline constexpr Color black{0.f, 0.f, 0.f};
inline constexpr Color white{1.f, 1.f, 1.f};
inline constexpr Color grey{0.55f, 0.55f, 0.55f};
inline constexpr Color light_grey{0.9f, 0.9f, 0.9f};

enum class Align { left, centre, right };

// Coordinates are in output pixels (floats, origin top-left); drawing happens on a grid
// `supersample` times finer and is box-filtered down when written, which anti-aliases edges.
class Canvas {
 public:
  Canvas(int width, int height, int supersample = 3)
      : width_(width), height_(height), ss_(supersample),
        pixels_(static_cast<std::size_t>(width) * height * supersample * supersample * 3, 1.f) {
    if (width <= 0 || height <= 0 || supersample <= 0)
      throw shape_error("Canvas: size " + std::to_string(width) + "x" + std::to_string(height) + " must be positive");
  }

  int width() const { return width_; }
  int height() const { return height_; }

  void fill_rect(float x0, float y0, float x1, float y1, Color c, float alpha = 1.f) {
    const int ax = to_fine(std::min(x0, x1)), bx = to_fine(std::max(x0, x1));
    const int ay = to_fine(std::min(y0, y1)), by = to_fine(std::max(y0, y1));
    for (int y = std::max(ay, 0); y < std::min(by, fine_h()); ++y)
      for (int x = std::max(ax, 0); x < std::min(bx, fine_w()); ++x) blend(x, y, c, alpha);
  }

  void stroke_rect(float x0, float y0, float x1, float y1, float width, Color c) {
    line(x0, y0, x1, y0, width, c);
    line(x1, y0, x1, y1, width, c);
    line(x1, y1, x0, y1, width, c);
    line(x0, y1, x0, y0, width, c);
  }

  // A segment of the given width with round caps (so polylines join without gaps).
  void line(float x0, float y0, float x1, float y1, float width, Color c, float alpha = 1.f) {
    const float s = static_cast<float>(ss_);
    const float ax = x0 * s, ay = y0 * s, bx = x1 * s, by = y1 * s, r = 0.5f * width * s;
    const float dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    const int lo_x = std::max(0, static_cast<int>(std::floor(std::min(ax, bx) - r)));
    const int hi_x = std::min(fine_w() - 1, static_cast<int>(std::ceil(std::max(ax, bx) + r)));
    const int lo_y = std::max(0, static_cast<int>(std::floor(std::min(ay, by) - r)));
    const int hi_y = std::min(fine_h() - 1, static_cast<int>(std::ceil(std::max(ay, by) + r)));
    for (int y = lo_y; y <= hi_y; ++y)
      for (int x = lo_x; x <= hi_x; ++x) {
        const float px = x + 0.5f - ax, py = y + 0.5f - ay;
        const float t = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.f, 1.f) : 0.f;
        const float ex = px - t * dx, ey = py - t * dy;
        if (ex * ex + ey * ey <= r * r) blend(x, y, c, alpha);
      }
  }

  // A polyline; `dash` > 0 draws dashes of that length (in pixels) with equal gaps.
  void polyline(const std::vector<float>& xs, const std::vector<float>& ys, float width, Color c, float dash = 0) {
    float travelled = 0;
    for (std::size_t i = 1; i < xs.size() && i < ys.size(); ++i) {
      const float dx = xs[i] - xs[i - 1], dy = ys[i] - ys[i - 1], len = std::hypot(dx, dy);
      if (dash <= 0 || len == 0) {
        line(xs[i - 1], ys[i - 1], xs[i], ys[i], width, c);
        continue;
      }
      // Split the segment at dash boundaries, drawing the "on" pieces.
      float at = 0;
      while (at < len) {
        const float phase = std::fmod(travelled + at, 2 * dash);
        const float piece = std::min(len - at, (phase < dash ? dash : 2 * dash) - phase);
        if (phase < dash) {
          const float t0 = at / len, t1 = (at + piece) / len;
          line(xs[i - 1] + t0 * dx, ys[i - 1] + t0 * dy, xs[i - 1] + t1 * dx, ys[i - 1] + t1 * dy, width, c);
        }
        at += piece;
      }
      travelled += len;
    }
  }

  // Fills the polygon (even-odd rule) with a translucent colour; used for std bands.
  void fill_polygon(const std::vector<float>& xs, const std::vector<float>& ys, Color c, float alpha) {
    const std::size_t n = std::min(xs.size(), ys.size());
    if (n < 3) return;
    const float s = static_cast<float>(ss_);
    std::vector<float> crossings;
    for (int y = 0; y < fine_h(); ++y) {
      const float fy = (y + 0.5f) / s;
      crossings.clear();
      for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        if ((ys[i] > fy) != (ys[j] > fy))
          crossings.push_back(xs[i] + (fy - ys[i]) / (ys[j] - ys[i]) * (xs[j] - xs[i]));
      }
      std::sort(crossings.begin(), crossings.end());
      for (std::size_t k = 0; k + 1 < crossings.size(); k += 2) {
        const int a = std::max(0, static_cast<int>(std::ceil(crossings[k] * s - 0.5f)));
        const int b = std::min(fine_w() - 1, static_cast<int>(std::floor(crossings[k + 1] * s - 0.5f)));
        for (int x = a; x <= b; ++x) blend(x, y, c, alpha);
      }
    }
  }

  // Width in pixels of `text` drawn at `scale` pixels per font cell.
  static float text_width(std::string_view text, float scale) {
    return text.empty() ? 0.f : scale * (glyph_advance * static_cast<float>(text.size()) - 1);
  }
  static float text_height(float scale) { return scale * glyph_height; }

  // Draws text with its top edge at y, aligned horizontally about x.
  void text(float x, float y, std::string_view str, float scale, Color c, Align align = Align::left) {
    float left = x - aligned_offset(str, scale, align);
    for (char ch : str) {
      for (int row = 0; row < glyph_height; ++row)
        for (int col = 0; col < glyph_width; ++col)
          if (glyph_ink(ch, col, row))
            fill_rect(left + col * scale, y + row * scale, left + (col + 1) * scale, y + (row + 1) * scale, c);
      left += glyph_advance * scale;
    }
  }

  // Draws text rotated 90 degrees counter-clockwise (reading bottom to top), its left edge at x,
  // centred (or aligned) vertically about y.
  void text_vertical(float x, float y, std::string_view str, float scale, Color c, Align align = Align::centre) {
    float bottom = y + aligned_offset(str, scale, align);
    for (char ch : str) {
      for (int row = 0; row < glyph_height; ++row)
        for (int col = 0; col < glyph_width; ++col)
          if (glyph_ink(ch, col, row))
            fill_rect(x + row * scale, bottom - (col + 1) * scale, x + (row + 1) * scale, bottom - col * scale, c);
      bottom -= glyph_advance * scale;
    }
  }

  // Box-filters the fine grid to the output size and writes an 8-bit RGB PNG.
  void write_png(const std::string& path) const {
    std::vector<std::uint8_t> out(static_cast<std::size_t>(width_) * height_ * 3);
    const float norm = 1.f / static_cast<float>(ss_ * ss_);
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x)
        for (int ch = 0; ch < 3; ++ch) {
          float sum = 0;
          for (int sy = 0; sy < ss_; ++sy)
            for (int sx = 0; sx < ss_; ++sx) sum += pixels_[index(x * ss_ + sx, y * ss_ + sy) + ch];
          out[(static_cast<std::size_t>(y) * width_ + x) * 3 + ch] =
              static_cast<std::uint8_t>(std::lround(std::clamp(sum * norm, 0.f, 1.f) * 255.f));
        }
    if (!stbi_write_png(path.c_str(), width_, height_, 3, out.data(), width_ * 3))
      throw io_error("Canvas::write_png: cannot write '" + path + "'");
  }

 private:
  int fine_w() const { return width_ * ss_; }
  int fine_h() const { return height_ * ss_; }
  int to_fine(float v) const { return static_cast<int>(std::lround(v * static_cast<float>(ss_))); }
  std::size_t index(int x, int y) const { return (static_cast<std::size_t>(y) * fine_w() + x) * 3; }
  static float aligned_offset(std::string_view str, float scale, Align align) {
    const float w = text_width(str, scale);
    return align == Align::left ? 0.f : align == Align::centre ? 0.5f * w : w;
  }
  void blend(int x, int y, Color c, float alpha) {
    float* p = &pixels_[index(x, y)];
    p[0] += alpha * (c.r - p[0]);
    p[1] += alpha * (c.g - p[1]);
    p[2] += alpha * (c.b - p[2]);
  }

  int width_, height_, ss_;
  std::vector<float> pixels_;
};

}  // namespace victor::rl::plot
