// Camera frames: a non-owning view of interleaved 8-bit pixels and an owning image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace victor {

// Interleaved 8-bit pixels, row-major, `channels` bytes per pixel (3 = RGB), rows `stride` bytes apart.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int channels = 3;
  std::ptrdiff_t stride = 0;  // bytes between rows; 0 means width * channels

  std::ptrdiff_t row_stride() const { return stride ? stride : std::ptrdiff_t(width) * channels; }
  const std::uint8_t* pixel(int x, int y) const { return data + y * row_stride() + std::ptrdiff_t(x) * channels; }
  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
};

// An owning, tightly packed image.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 3;
  std::vector<std::uint8_t> pixels;

  Image() = default;
  Image(int w, int h, int c = 3) : width(w), height(h), channels(c), pixels(std::size_t(w) * h * c, 0) {}
  ImageView view() const { return {pixels.data(), width, height, channels, 0}; }
  std::uint8_t* pixel(int x, int y) { return pixels.data() + (std::size_t(y) * width + x) * channels; }
};

}  // namespace victor
