// Frame PNGs and the labelled contact sheet (see contact_sheet.hpp); text by stb_easy_font.
#include "contact_sheet.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <stb/stb_easy_font.h>

#include "victor/io/image_io.hpp"

namespace victor::toyworld {

namespace {

// Draws `text` at (x, y) with every font pixel scaled by `scale`.
void draw_text(Image& img, int x, int y, const std::string& text, int scale, Rgb c) {
  static thread_local std::vector<char> quads(1 << 16);
  const int n = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr, quads.data(), int(quads.size()));
  for (int q = 0; q < n; ++q) {
    const float* v = reinterpret_cast<const float*>(quads.data() + q * 64);  // 4 vertices of 16 bytes
    const int x0 = x + int(v[0] * scale), y0 = y + int(v[1] * scale);
    const int x1 = x + int(v[8] * scale), y1 = y + int(v[9] * scale);
    for (int yy = std::max(0, y0); yy < std::min(img.height, y1); ++yy)
      for (int xx = std::max(0, x0); xx < std::min(img.width, x1); ++xx) {
        std::uint8_t* p = img.pixel(xx, yy);
        p[0] = c.r, p[1] = c.g, p[2] = c.b;
      }
  }
}

void blit(Image& dst, const Image& src, int x, int y) {
  for (int r = 0; r < src.height; ++r)
    std::copy_n(src.pixels.data() + std::size_t(r) * src.width * 3, std::size_t(src.width) * 3, dst.pixel(x, y + r));
}

}  // namespace

std::size_t write_rollout_pngs(const Rollout& r, const Renderer& renderer, std::string_view title,
                               const std::filesystem::path& dir, int per_row) {
  std::filesystem::create_directories(dir);
  std::vector<Image> frames(r.frames.size());
  for (std::size_t t = 0; t < r.frames.size(); ++t) {
    renderer.render(r.frames[t], frames[t]);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04zu.png", t);
    io::save_png(dir / name, frames[t].view());
  }

  // Segments of consecutive frames with the same motion label.
  std::vector<std::pair<std::size_t, std::size_t>> segments;
  for (std::size_t t = 0; t < r.frames.size(); ++t)
    if (segments.empty() || r.motion[t] != r.motion[segments.back().first]) segments.push_back({t, t + 1});
    else segments.back().second = t + 1;

  const int n = renderer.width(), fh = renderer.height(), gap = 6, margin = 12, label_h = 26, caption_h = 16;
  const int row_h = label_h + fh + caption_h + gap;
  const int title_w = 2 * stb_easy_font_width(const_cast<char*>(std::string(title).c_str()));
  Image sheet(std::max({2 * margin + per_row * (n + gap), 2 * margin + title_w, 720}),
              margin + 40 + int(segments.size()) * row_h + margin, 3);
  std::fill(sheet.pixels.begin(), sheet.pixels.end(), std::uint8_t(250));
  const Rgb ink{20, 20, 30}, grey{90, 90, 100};
  draw_text(sheet, margin, margin, std::string(title), 2, ink);
  draw_text(sheet, margin, margin + 20, std::to_string(r.frames.size()) + " frames, " + std::to_string(segments.size()) +
                                            " motions" + (r.success ? ", success" : ", not successful"), 1, grey);
  int y = margin + 40;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const auto [a, b] = segments[s];
    const int m = r.motion[a];
    const std::string label = std::to_string(s + 1) + ". " + (m < 0 ? std::string(arbitrary_movement) : std::string(description(Motion(m))));
    draw_text(sheet, margin, y + 4, label, 2, ink);
    const std::size_t count = std::min<std::size_t>(b - a, std::size_t(per_row));
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t t = count == 1 ? a : a + k * (b - a - 1) / (count - 1);
      const int x = margin + int(k) * (n + gap);
      blit(sheet, frames[t], x, y + label_h);
      char cap[48];
      std::snprintf(cap, sizeof cap, "t=%zu  %.0f%%", t, 100.0 * r.progress[t]);
      draw_text(sheet, x, y + label_h + fh + 3, cap, 1, grey);
    }
    y += row_h;
  }
  io::save_png(dir / "contact_sheet.png", sheet.view());
  return frames.size();
}

}  // namespace victor::toyworld
