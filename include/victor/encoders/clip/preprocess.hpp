// CLIP's image preprocessing (OpenAI clip._transform): torchvision Resize(224, BICUBIC) on Pillow, CenterCrop(224),
// ToTensor and Normalize with CLIP's mean and std, giving 3 x 224 x 224 CHW floats; bit-exact before normalising.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "victor/encoders/clip/resample_bicubic.hpp"
#include "victor/error.hpp"
#include "victor/image.hpp"
#include "victor/io/image_io.hpp"
#include "victor/tensor.hpp"

namespace victor::clip {

// Where the resize and the centre crop put an image.
struct CropGeometry {
  int resized_width = 0;
  int resized_height = 0;
  int left = 0;
  int top = 0;
};

// Reusable buffers, so preprocessing a stream of frames of one size allocates nothing after the first.
struct PreprocessScratch {
  resample::Scratch resample;
  std::vector<std::uint8_t> crop;
};

// The policy: output size and normalisation constants (defaults: OpenAI CLIP).
struct Preprocessor {
  int size = 224;
  std::array<float, 3> mean = {0.48145466f, 0.4578275f, 0.40821073f};
  std::array<float, 3> stddev = {0.26862954f, 0.26130258f, 0.27577711f};

  std::size_t output_size() const { return 3 * std::size_t(size) * std::size_t(size); }

  // torchvision's arithmetic: the short side becomes `size`, the long side int(size * long / short) (truncated);
  // the crop starts at int(round((resized - size) / 2.0)), Python's round() rounding halves to even.
  CropGeometry geometry(int width, int height) const {
    if (width <= 0 || height <= 0)
      throw shape_error("clip preprocess: image " + std::to_string(width) + "x" + std::to_string(height) + " is empty");
    const bool portrait = width <= height;
    const std::int64_t short_side = portrait ? width : height, long_side = portrait ? height : width;
    const std::int64_t resized_long = std::int64_t(size) * long_side / short_side;
    if (resized_long > (std::int64_t(1) << 30))
      throw shape_error("clip preprocess: image " + std::to_string(width) + "x" + std::to_string(height) +
                        " is too elongated to resize");
    CropGeometry g;
    g.resized_width = portrait ? size : int(resized_long);
    g.resized_height = portrait ? int(resized_long) : size;
    auto centre = [&](int resized) {
      const int twice = resized - size;  // round(twice / 2), halves to even
      return twice % 2 == 0 ? twice / 2 : ((twice / 2) % 2 == 0 ? twice / 2 : twice / 2 + 1);
    };
    g.left = centre(g.resized_width);
    g.top = centre(g.resized_height);
    return g;
  }

  // The resized and cropped image before normalisation: size x size packed RGB, as Pillow computes it.
  void crop_rgb(const ImageView& image, std::span<std::uint8_t> out, PreprocessScratch& scratch) const {
    const CropGeometry g = geometry(image.width, image.height);
    resample::resize_window(image, g.resized_width, g.resized_height, g.left, g.top, size, size, out, scratch.resample);
  }

  // ToTensor and Normalize: CHW floats, (v / 255 - mean) / std in fp32 like torchvision.
  void operator()(const ImageView& image, std::span<float> out, PreprocessScratch& scratch) const {
    if (out.size() != output_size())
      throw shape_error("clip preprocess: output holds " + std::to_string(out.size()) + " floats, need 3 x " +
                        std::to_string(size) + " x " + std::to_string(size));
    const std::size_t plane = std::size_t(size) * std::size_t(size);
    scratch.crop.resize(plane * 3);
    crop_rgb(image, scratch.crop, scratch);
    for (std::size_t c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < plane; ++i)
        out[c * plane + i] = (float(scratch.crop[i * 3 + c]) / 255.0f - mean[c]) / stddev[c];
  }

  // With a per-thread scratch: safe to call from several threads, allocation-free in steady state.
  void operator()(const ImageView& image, std::span<float> out) const {
    thread_local PreprocessScratch scratch;
    (*this)(image, out, scratch);
  }

  // One image as a 3 x (size * size) matrix (a row per channel).
  Matrix operator()(const ImageView& image) const {
    Matrix m(3, Eigen::Index(size) * size);
    (*this)(image, std::span<float>(m.data(), std::size_t(m.size())));
    return m;
  }

  // A PNG, JPEG or BMP file.
  void operator()(const std::filesystem::path& path, std::span<float> out) const {
    const Image image = io::load_image(path);
    (*this)(image.view(), out);
  }
};

}  // namespace victor::clip
