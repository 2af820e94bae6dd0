// A small trainable convolutional image encoder for toy frames: strided 2-D convolutions with ReLU (each an
// im2col GEMM, exact backward by col2im), then an MLP to the embedding; satisfies ImageEncoder and
// TrainableImageEncoder. Translation-equivariant, so it sees a gripper next to a block anywhere on the table.
#pragma once

#include <array>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/nn/linear.hpp"
#include "victor/nn/mlp.hpp"
#include "victor/stage/crop.hpp"
#include "victor/tensor.hpp"

namespace victor {

struct ConvEncoderConfig {
  int input = 64;                   // frames are resampled to input wide x input_height high RGB
  int input_height = 0;             // 0: input, a square (a frame of views stacked is taller than wide)
  std::vector<int> channels{8, 16, 32};  // output channels of each convolution
  int kernel = 4, stride = 2, pad = 1;   // shared by every convolution: 4/2/1 halves the size
  std::vector<int> hidden{};        // hidden widths of the MLP after the convolutions
  int dim = 128;                    // embedding width (the base embedding f of §4.3)
};

namespace nn {

// Large batches are cut into this many blocks of whole images, each on its own OpenMP thread, and the
// weight gradients of the blocks summed in block order: the same bits whatever the number of threads.
inline constexpr int conv_blocks = 4;
inline constexpr Eigen::Index conv_parallel_images = 32;  // smaller batches (one step of a few environments) run serially

// f(0) ... f(n - 1), on OpenMP threads when `parallel`. The serial path opens no OpenMP region at all: Eigen
// inside even an inactive one starts a nested team of fresh threads for every product it parallelises.
template <class F>
void for_each_index(Eigen::Index n, bool parallel, F&& f) {
  if (parallel) {
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) f(i);
  } else {
    for (Eigen::Index i = 0; i < n; ++i) f(i);
  }
}

// Images [first, last) of block b of a batch.
inline std::pair<Eigen::Index, Eigen::Index> conv_block(Eigen::Index images, int b) {
  return {images * b / conv_blocks, images * (b + 1) / conv_blocks};
}

// A 2-D convolution on images stored as pixel rows: an activation is (images·height·width) x channels,
// row-major, so one image's block of rows is its HWC layout. weight is [out, kernel·kernel·in] with the
// columns ordered (ky, kx, in); checkpoints keep the shape [out, kernel, kernel, in].
template <class T>
struct Conv2d {
  int in_h = 0, in_w = 0, in_c = 0, out_c = 0, k = 1, stride = 1, pad = 0;
  Linear<T> linear;  // the GEMM over patches: weight [out, k·k·in], bias [1, out]

  Conv2d() = default;
  Conv2d(int h, int w, int c, int out, int kernel, int s, int p, Rng& rng)
      : in_h(h), in_w(w), in_c(c), out_c(out), k(kernel), stride(s), pad(p), linear(kernel * kernel * c, out, rng) {
    if (out_h() <= 0 || out_w() <= 0)
      throw shape_error("Conv2d: a " + std::to_string(h) + "x" + std::to_string(w) + " input is too small for kernel " +
                        std::to_string(kernel) + ", stride " + std::to_string(s) + ", padding " + std::to_string(p));
  }
  int out_h() const { return (in_h + 2 * pad - k) / stride + 1; }
  int out_w() const { return (in_w + 2 * pad - k) / stride + 1; }

  // patches: (images·out_h·out_w) x (k·k·in), zero outside the image.
  void im2col(const Mat<T>& x, Eigen::Index images, Mat<T>& patches) const {
    const int oh = out_h(), ow = out_w();
    patches.resize(images * oh * ow, Eigen::Index(k) * k * in_c);
    for_each_index(images, images >= conv_parallel_images, [&](Eigen::Index n) {
      patches.middleRows(n * oh * ow, oh * ow).setZero();
      for (int oy = 0; oy < oh; ++oy)
        for (int ox = 0; ox < ow; ++ox) {
          T* row = patches.row((n * oh + oy) * ow + ox).data();
          for (int ky = 0; ky < k; ++ky) {
            const int y = oy * stride - pad + ky;
            if (y < 0 || y >= in_h) continue;
            for (int kx = 0; kx < k; ++kx) {
              const int xx = ox * stride - pad + kx;
              if (xx < 0 || xx >= in_w) continue;
              const T* src = x.row((n * in_h + y) * in_w + xx).data();
              std::copy(src, src + in_c, row + (ky * k + kx) * in_c);
            }
          }
        }
    });
  }
  // The adjoint of im2col: every patch entry is added back to the input pixel it came from.
  void col2im(const Mat<T>& dpatches, Eigen::Index images, Mat<T>& dx) const {
    const int oh = out_h(), ow = out_w();
    dx.resize(images * in_h * in_w, in_c);
    for_each_index(images, images >= conv_parallel_images, [&](Eigen::Index n) {  // image n's patches add only to its pixels
      dx.middleRows(n * in_h * in_w, Eigen::Index(in_h) * in_w).setZero();
      for (int oy = 0; oy < oh; ++oy)
        for (int ox = 0; ox < ow; ++ox) {
          const T* row = dpatches.row((n * oh + oy) * ow + ox).data();
          for (int ky = 0; ky < k; ++ky) {
            const int y = oy * stride - pad + ky;
            if (y < 0 || y >= in_h) continue;
            for (int kx = 0; kx < k; ++kx) {
              const int xx = ox * stride - pad + kx;
              if (xx < 0 || xx >= in_w) continue;
              T* dst = dx.row((n * in_h + y) * in_w + xx).data();
              const T* src = row + (ky * k + kx) * in_c;
              for (int c = 0; c < in_c; ++c) dst[c] += src[c];
            }
          }
        }
    });
  }

  // pre = patches W^T + b, block by block.
  void forward(const Mat<T>& patches, Eigen::Index images, Mat<T>& pre) const {
    pre.resize(patches.rows(), out_c);
    const Eigen::Index per = images ? patches.rows() / images : 0;
    for_each_index(conv_blocks, images >= conv_parallel_images, [&](Eigen::Index b) {
      const auto [first, last] = conv_block(images, int(b));
      auto out = pre.middleRows(first * per, (last - first) * per);
      out.noalias() = patches.middleRows(first * per, (last - first) * per) * linear.weight.transpose();
      out.rowwise() += linear.bias.row(0);
    });
  }

  // Accumulates dL/dW += dpre^T patches and dL/db (each block's part, summed in block order); writes
  // dL/dpatches = dpre W when `dpatches` is given.
  void backward(const Mat<T>& patches, const Mat<T>& dpre, Eigen::Index images, Mat<T>* dpatches) {
    const Eigen::Index per = images ? patches.rows() / images : 0;
    std::array<Mat<T>, conv_blocks> dw;
    std::array<Mat<T>, conv_blocks> db;
    if (dpatches) dpatches->resize(patches.rows(), patches.cols());
    for_each_index(conv_blocks, images >= conv_parallel_images, [&](Eigen::Index b) {
      const auto [first, last] = conv_block(images, int(b));
      const auto rows = dpre.middleRows(first * per, (last - first) * per);
      if (first == last) {
        dw[std::size_t(b)].setZero(linear.weight.rows(), linear.weight.cols());
        db[std::size_t(b)].setZero(1, linear.weight.rows());
        return;
      }
      dw[std::size_t(b)].noalias() = rows.transpose() * patches.middleRows(first * per, (last - first) * per);
      db[std::size_t(b)] = rows.colwise().sum();
      if (dpatches) dpatches->middleRows(first * per, (last - first) * per).noalias() = rows * linear.weight;
    });
    for (int b = 0; b < conv_blocks; ++b) {
      linear.weight_grad += dw[std::size_t(b)];
      linear.bias_grad += db[std::size_t(b)];
    }
  }

  void collect(Parameters<T>& out, const std::string& prefix) {
    out.push_back({prefix + "weight", &linear.weight, &linear.weight_grad, {out_c, k, k, in_c}});
    out.push_back({prefix + "bias", &linear.bias, &linear.bias_grad, {out_c}});
  }
};

}  // namespace nn

template <class T = float>
class ConvEncoder {
 public:
  using scalar_type = T;
  struct tape_type {
    nn::Mat<T> pixels;  // (images·input·input) x 3: the frames as pixel rows
    std::vector<nn::Mat<T>> patches, pre, post;  // per convolution
    nn::MlpTape<T> mlp;
    nn::Mat<T> flat, grad;  // scratch
    // Per convolution, the gradients at its output, before its ReLU and at its patches: kept, since freeing and
    // reallocating tens of megabytes every step costs more in page faults than the arithmetic.
    std::vector<nn::Mat<T>> upstream, dpre, grad_patches;
  };

  ConvEncoder() = default;
  ConvEncoder(ConvEncoderConfig config, nn::Rng& rng) : config_(std::move(config)) {
    if (config_.input <= 0 || config_.input_height < 0 || config_.dim <= 0 || config_.channels.empty())
      throw shape_error("ConvEncoder: input size, dim and at least one convolution are required, and input_height "
                        "0 (square) or more");
    int h = input_height(), w = config_.input, c = 3;
    for (int out : config_.channels) {
      convs_.emplace_back(h, w, c, out, config_.kernel, config_.stride, config_.pad, rng);
      h = convs_.back().out_h(), w = convs_.back().out_w(), c = out;
    }
    std::vector<int> widths{h * w * c};
    widths.insert(widths.end(), config_.hidden.begin(), config_.hidden.end());
    widths.push_back(config_.dim);
    mlp_ = nn::Mlp<T>(widths, nn::Activation::relu, rng);
  }

  const ConvEncoderConfig& config() const { return config_; }
  std::size_t dim() const { return std::size_t(config_.dim); }
  int input_height() const { return config_.input_height ? config_.input_height : config_.input; }

  void encode(std::span<const ImageView> batch, Matrix& out) const {
    thread_local tape_type tape;
    thread_local nn::Mat<T> f;
    forward(batch, f, tape);
    out = f.template cast<float>();
  }

  void forward(std::span<const ImageView> batch, nn::Mat<T>& f, tape_type& tape) const {
    const int w = config_.input, h = input_height();
    const auto images = Eigen::Index(batch.size());
    tape.pixels.resize(images * w * h, 3);
    nn::for_each_index(images, images >= nn::conv_parallel_images, [&](Eigen::Index i) {
      crop_resize(batch[std::size_t(i)], whole_image(batch[std::size_t(i)]), w, h,
                  tape.pixels.data() + std::size_t(i) * std::size_t(w * h * 3));
    });
    tape.patches.resize(convs_.size());
    tape.pre.resize(convs_.size());
    tape.post.resize(convs_.size());
    for (std::size_t l = 0; l < convs_.size(); ++l) {
      convs_[l].im2col(l == 0 ? tape.pixels : tape.post[l - 1], images, tape.patches[l]);
      convs_[l].forward(tape.patches[l], images, tape.pre[l]);
      tape.post[l] = tape.pre[l].cwiseMax(T(0));
    }
    tape.flat = Eigen::Map<const nn::Mat<T>>(tape.post.back().data(), images, images ? tape.post.back().size() / images : 0);
    mlp_.forward(tape.flat, f, tape.mlp);
  }

  void backward(tape_type& tape, const nn::Mat<T>& df) {
    const Eigen::Index images = tape.flat.rows();
    mlp_.backward(tape.flat, tape.mlp, df, &tape.grad);
    // tape.grad: images x (h·w·c) -> pixel rows of the last convolution's output.
    tape.upstream.resize(convs_.size());
    tape.dpre.resize(convs_.size());
    tape.grad_patches.resize(convs_.size());
    tape.upstream.back() = Eigen::Map<const nn::Mat<T>>(tape.grad.data(), tape.post.back().rows(), tape.post.back().cols());
    for (std::size_t l = convs_.size(); l-- > 0;) {
      tape.dpre[l] = (tape.pre[l].array() > T(0)).select(tape.upstream[l], T(0));
      if (l == 0) {
        convs_[0].backward(tape.patches[0], tape.dpre[0], images, nullptr);
        break;
      }
      convs_[l].backward(tape.patches[l], tape.dpre[l], images, &tape.grad_patches[l]);
      convs_[l].col2im(tape.grad_patches[l], images, tape.upstream[l - 1]);
    }
  }

  void collect(nn::Parameters<T>& out, const std::string& prefix) {
    for (std::size_t l = 0; l < convs_.size(); ++l) convs_[l].collect(out, prefix + "conv" + std::to_string(l) + ".");
    mlp_.collect(out, prefix + "mlp.");
  }

 private:
  ConvEncoderConfig config_;
  std::vector<nn::Conv2d<T>> convs_;
  nn::Mlp<T> mlp_;
};

}  // namespace victor
