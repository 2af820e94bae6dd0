// A small trainable image encoder for toy frames: bilinear downsampling to input x input RGB, then an MLP,
// with an exact backward pass; satisfies ImageEncoder and TrainableImageEncoder.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "victor/nn/mlp.hpp"
#include "victor/stage/crop.hpp"
#include "victor/tensor.hpp"

namespace victor {

struct PixelEncoderConfig {
  int input = 32;                // frames are resampled to input x input RGB
  std::vector<int> hidden{256};  // hidden widths of the MLP
  int dim = 128;                 // embedding width (the base embedding f of §4.3)
  nn::Activation activation = nn::Activation::relu;
};

template <class T = float>
class PixelEncoder {
 public:
  using scalar_type = T;
  struct tape_type {
    nn::Mat<T> pixels;  // batch x input·input·3
    nn::MlpTape<T> mlp;
  };

  PixelEncoder() = default;
  PixelEncoder(PixelEncoderConfig config, nn::Rng& rng) : config_(std::move(config)) {
    if (config_.input <= 0 || config_.dim <= 0) throw shape_error("PixelEncoder: input size and dim must be positive");
    std::vector<int> widths{config_.input * config_.input * 3};
    widths.insert(widths.end(), config_.hidden.begin(), config_.hidden.end());
    widths.push_back(config_.dim);
    mlp_ = nn::Mlp<T>(widths, config_.activation, rng);
  }

  const PixelEncoderConfig& config() const { return config_; }
  std::size_t dim() const { return std::size_t(config_.dim); }

  // ImageEncoder: out = f for every frame (fp32). Scratch is thread_local, so concurrent calls are safe.
  void encode(std::span<const ImageView> batch, Matrix& out) const {
    thread_local tape_type tape;
    thread_local nn::Mat<T> f;
    forward(batch, f, tape);
    out = f.template cast<float>();
  }

  void forward(std::span<const ImageView> batch, nn::Mat<T>& f, tape_type& tape) const {
    pixels(batch, tape.pixels);
    mlp_.forward(tape.pixels, f, tape.mlp);
  }
  void forward_pixels(const nn::Mat<T>& x, nn::Mat<T>& f, tape_type& tape) const { mlp_.forward(x, f, tape.mlp); }
  void backward(tape_type& tape, const nn::Mat<T>& df) { mlp_.backward(tape.pixels, tape.mlp, df, nullptr); }
  void backward_pixels(const nn::Mat<T>& x, tape_type& tape, const nn::Mat<T>& df) {
    mlp_.backward(x, tape.mlp, df, nullptr);
  }
  void collect(nn::Parameters<T>& out, const std::string& prefix) { mlp_.collect(out, prefix); }

  // The network input of each frame: one row of input·input·3 values in [-0.5, 0.5].
  void pixels(std::span<const ImageView> batch, nn::Mat<T>& x) const {
    const int n = config_.input;
    x.resize(Eigen::Index(batch.size()), Eigen::Index(n) * n * 3);
    for (std::size_t i = 0; i < batch.size(); ++i)
      crop_resize(batch[i], whole_image(batch[i]), n, n, x.row(Eigen::Index(i)).data());
  }

 private:
  PixelEncoderConfig config_;
  nn::Mlp<T> mlp_;
};

}  // namespace victor
