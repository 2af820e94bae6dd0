// Pillow 9.4's Image.resize(size, BICUBIC) on 8-bit RGB, bit for bit, restricted to an output window (the
// centre crop) so an extreme upscale costs only the pixels kept. Facts from Pillow's libImaging/Resample.c:
// antialiased support scaled by the downscale factor, the a = -0.5 cubic kernel, coefficients normalised in
// double then rounded to 22-bit fixed point, a horizontal pass then a vertical pass, uint8 clipping after each.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "victor/error.hpp"
#include "victor/image.hpp"

// Pillow's double arithmetic must not be fused into FMAs (possible under -march=native), or a coefficient
// rounds differently now and then.
#if defined(__clang__)
#define VICTOR_NO_FP_CONTRACT
#define VICTOR_FP_CONTRACT_OFF _Pragma("clang fp contract(off)")
#elif defined(__GNUC__)
#define VICTOR_NO_FP_CONTRACT [[gnu::optimize("fp-contract=off")]]
#define VICTOR_FP_CONTRACT_OFF
#else
#define VICTOR_NO_FP_CONTRACT
#define VICTOR_FP_CONTRACT_OFF
#endif

namespace victor::clip::resample {

inline constexpr int precision_bits = 32 - 8 - 2;  // 8 bits of result, 2 of headroom for negative lobes
inline constexpr double bicubic_support = 2.0;

// Keys' cubic convolution kernel with a = -0.5.
VICTOR_NO_FP_CONTRACT inline double bicubic(double x) {
  VICTOR_FP_CONTRACT_OFF
  constexpr double a = -0.5;
  if (x < 0.0) x = -x;
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1;
  if (x < 2.0) return (((x - 5) * x + 8) * x - 4) * a;
  return 0.0;
}

// Fixed-point filter taps of output positions [first, first + count) when resizing in_size -> out_size:
// output i reads inputs bounds[2i] .. bounds[2i] + bounds[2i+1] - 1 with weights taps[i * ksize + k].
struct Taps {
  int ksize = 0;
  std::vector<int> bounds;
  std::vector<std::int32_t> taps;
  std::vector<double> weights;  // scratch for the double coefficients before rounding
};

VICTOR_NO_FP_CONTRACT inline void compute_taps(int in_size, int out_size, int first, int count, Taps& t) {
  VICTOR_FP_CONTRACT_OFF
  const double scale = double(in_size) / out_size;
  const double filterscale = std::max(scale, 1.0);
  const double support = bicubic_support * filterscale;
  t.ksize = int(std::ceil(support)) * 2 + 1;
  t.bounds.resize(std::size_t(count) * 2);
  t.taps.assign(std::size_t(count) * std::size_t(t.ksize), 0);
  t.weights.resize(std::size_t(t.ksize));
  const double ss = 1.0 / filterscale;
  for (int i = 0; i < count; ++i) {
    const int xx = first + i;
    const double center = (xx + 0.5) * scale;
    // Pillow rounds the window ends by adding 0.5 and truncating toward zero.
    const int xmin = std::max(int(center - support + 0.5), 0);
    const int xmax = std::min(int(center + support + 0.5), in_size) - xmin;
    double ww = 0.0;
    for (int x = 0; x < xmax; ++x) {
      const double w = bicubic((x + xmin - center + 0.5) * ss);
      t.weights[std::size_t(x)] = w;
      ww += w;
    }
    std::int32_t* k = &t.taps[std::size_t(i) * std::size_t(t.ksize)];
    for (int x = 0; x < xmax; ++x) {
      const double w = ww != 0.0 ? t.weights[std::size_t(x)] / ww : t.weights[std::size_t(x)];
      k[x] = std::int32_t(w < 0 ? -0.5 + w * (1 << precision_bits) : 0.5 + w * (1 << precision_bits));
    }
    t.bounds[std::size_t(i) * 2] = xmin;
    t.bounds[std::size_t(i) * 2 + 1] = xmax;
  }
}

// Rounds a fixed-point sum (which started at one half) to a byte: Pillow's clip8.
inline std::uint8_t clip8(std::int32_t v) { return std::uint8_t(std::clamp(v >> precision_bits, 0, 255)); }

struct Scratch {
  Taps horizontal, vertical;
  std::vector<std::uint8_t> rows;   // the horizontal pass, packed RGB
  std::vector<std::int32_t> sums;  // one output row of the vertical pass
};

// The window [left, left + width) x [top, top + height) of `image` resized to out_w x out_h, as packed RGB
// (grey input is replicated, a 4th channel ignored, like Pillow's convert("RGB") before resizing).
inline void resize_window(const ImageView& image, int out_w, int out_h, int left, int top, int width, int height,
                          std::span<std::uint8_t> out, Scratch& s) {
  if (image.empty() || (image.channels != 1 && image.channels != 3 && image.channels != 4))
    throw shape_error("resize: need a non-empty 1-, 3- or 4-channel image, got " + std::to_string(image.width) + "x" +
                      std::to_string(image.height) + "x" + std::to_string(image.channels));
  if (out.size() != std::size_t(width) * std::size_t(height) * 3)
    throw shape_error("resize: output holds " + std::to_string(out.size()) + " bytes, the window needs " +
                      std::to_string(std::size_t(width) * std::size_t(height) * 3));
  const int c1 = image.channels == 1 ? 0 : 1, c2 = image.channels == 1 ? 0 : 2;
  const bool need_horizontal = out_w != image.width, need_vertical = out_h != image.height;

  // Rows of the source the vertical pass reads (all of the window's rows when there is no vertical pass).
  int row_first = top, row_count = height;
  if (need_vertical) {
    compute_taps(image.height, out_h, top, height, s.vertical);
    row_first = s.vertical.bounds[0];
    row_count = s.vertical.bounds[std::size_t(height - 1) * 2] + s.vertical.bounds[std::size_t(height - 1) * 2 + 1] - row_first;
  }

  // Horizontal pass (or a copy of the window's columns) into `rows`: row_count x width, packed RGB.
  s.rows.resize(std::size_t(row_count) * std::size_t(width) * 3);
  if (need_horizontal) compute_taps(image.width, out_w, left, width, s.horizontal);
  for (int y = 0; y < row_count; ++y) {
    std::uint8_t* dst = &s.rows[std::size_t(y) * std::size_t(width) * 3];
    const std::uint8_t* src = image.pixel(0, row_first + y);
    const std::ptrdiff_t px = image.channels;
    for (int x = 0; x < width; ++x, dst += 3) {
      if (!need_horizontal) {
        const std::uint8_t* p = src + (left + x) * px;
        dst[0] = p[0], dst[1] = p[c1], dst[2] = p[c2];
        continue;
      }
      const int xmin = s.horizontal.bounds[std::size_t(x) * 2], n = s.horizontal.bounds[std::size_t(x) * 2 + 1];
      const std::int32_t* k = &s.horizontal.taps[std::size_t(x) * std::size_t(s.horizontal.ksize)];
      std::int32_t r = 1 << (precision_bits - 1), g = r, b = r;
      const std::uint8_t* p = src + xmin * px;
      for (int i = 0; i < n; ++i, p += px) {
        r += p[0] * k[i];
        g += p[c1] * k[i];
        b += p[c2] * k[i];
      }
      dst[0] = clip8(r), dst[1] = clip8(g), dst[2] = clip8(b);
    }
  }

  // Vertical pass (or the rows as they are), accumulated a whole row at a time so it vectorises.
  const std::size_t row_bytes = std::size_t(width) * 3;
  s.sums.resize(row_bytes);
  for (int y = 0; y < height; ++y) {
    std::uint8_t* dst = &out[std::size_t(y) * row_bytes];
    if (!need_vertical) {
      std::copy_n(&s.rows[std::size_t(y) * row_bytes], row_bytes, dst);
      continue;
    }
    const int ymin = s.vertical.bounds[std::size_t(y) * 2] - row_first, n = s.vertical.bounds[std::size_t(y) * 2 + 1];
    const std::int32_t* k = &s.vertical.taps[std::size_t(y) * std::size_t(s.vertical.ksize)];
    std::fill(s.sums.begin(), s.sums.end(), std::int32_t(1) << (precision_bits - 1));
    for (int j = 0; j < n; ++j) {
      const std::uint8_t* p = &s.rows[std::size_t(ymin + j) * row_bytes];
      const std::int32_t kj = k[j];
      for (std::size_t i = 0; i < row_bytes; ++i) s.sums[i] += p[i] * kj;
    }
    for (std::size_t i = 0; i < row_bytes; ++i) dst[i] = clip8(s.sums[i]);
  }
}

}  // namespace victor::clip::resample

#undef VICTOR_NO_FP_CONTRACT
#undef VICTOR_FP_CONTRACT_OFF
