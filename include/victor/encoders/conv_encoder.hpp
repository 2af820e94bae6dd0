// A small trainable convolutional image encoder for toy frames: strided 2-D convolutions with ReLU (each an
// im2col GEMM, exact backward by col2im), then an MLP to the embedding; satisfies ImageEncoder and
// TrainableImageEncoder. Translation-equivariant, so it sees a gripper next to a block anywhere on the table.
// Optionally (keypoints) the MLP also reads a spatial softmax of the last convolution (Levine et al., "End-to-End
// Training of Deep Visuomotor Policies", 2016): per channel, where its activation peaks, as coordinates.
#pragma once

#include <algorithm>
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
  // Beyond the paper: the MLP reads, beside the flattened last map, each of its channels' expected (x, y) in
  // [-1, 1] under a softmax over positions of gain_c x the channel's pre-ReLU map (gain_c trained, from 1), so a
  // distance such as gripper to block, a reach's progress, is a difference of two inputs. A frame of views stacked
  // (input_height a multiple of input) has keypoints per view, so one channel finds the gripper in each.
  bool keypoints = false;

  int height() const { return input_height ? input_height : input; }  // the rows of the frames read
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

// A spatial softmax over a map of pixel rows ((images·h·w) x c): per image and channel, p = softmax over the h·w
// positions of gain_c · map, and the keypoint (Σ p x, Σ p y), x and y spanning [-1, 1] across the map (0 for a
// size of 1). Output images x 2c, the columns (x, y) per channel.
template <class T>
struct SpatialSoftmax {
  int h = 0, w = 0, c = 0;
  Mat<T> gain, gain_grad;  // 1 x c

  SpatialSoftmax() = default;
  SpatialSoftmax(int height, int width, int channels)
      : h(height), w(width), c(channels), gain(Mat<T>::Ones(1, channels)), gain_grad(Mat<T>::Zero(1, channels)) {}

  static T coordinate(int i, int size) { return size > 1 ? T(-1) + T(2) * T(i) / T(size - 1) : T(0); }

  // softmax: the p of every position, kept for backward.
  void forward(const Mat<T>& map, Eigen::Index images, Mat<T>& softmax, Mat<T>& keypoints) const {
    const Eigen::Index hw = Eigen::Index(h) * w;
    softmax.resize(map.rows(), c);
    keypoints.resize(images, 2 * c);
    for_each_index(images, images >= conv_parallel_images, [&](Eigen::Index n) {
      auto p = softmax.middleRows(n * hw, hw).array();
      p = map.middleRows(n * hw, hw).array().rowwise() * gain.row(0).array();
      const Eigen::Array<T, 1, Eigen::Dynamic> peak = p.colwise().maxCoeff();
      p = (p.rowwise() - peak).exp();  // shifted by the peak: no overflow
      const Eigen::Array<T, 1, Eigen::Dynamic> total = p.colwise().sum();
      p.rowwise() /= total;
      for (int ch = 0; ch < c; ++ch) {
        T x = 0, y = 0;
        for (int i = 0; i < hw; ++i) {
          x += p(i, ch) * coordinate(i % w, w);
          y += p(i, ch) * coordinate(i / w, h);
        }
        keypoints(n, 2 * ch) = x, keypoints(n, 2 * ch + 1) = y;
      }
    });
  }

  // Adds dL/dmap to dmap and accumulates dL/dgain, from dL/dkeypoints. With s = gain · map,
  // dL/ds_i = p_i ((x_i - x̄) dL/dx̄ + (y_i - ȳ) dL/dȳ).
  void backward(const Mat<T>& map, const Mat<T>& softmax, const Mat<T>& keypoints, Eigen::Ref<const Mat<T>> dkeypoints,
                Eigen::Index images, Mat<T>& dmap) {
    const Eigen::Index hw = Eigen::Index(h) * w;
    Mat<T> dgain = Mat<T>::Zero(images, c);  // per image, summed in image order: the same bits on any threads
    for_each_index(images, images >= conv_parallel_images, [&](Eigen::Index n) {
      for (int ch = 0; ch < c; ++ch) {
        const T gx = dkeypoints(n, 2 * ch), gy = dkeypoints(n, 2 * ch + 1);
        const T x = keypoints(n, 2 * ch), y = keypoints(n, 2 * ch + 1);
        for (int i = 0; i < hw; ++i) {
          const Eigen::Index r = n * hw + i;
          const T ds = softmax(r, ch) * ((coordinate(i % w, w) - x) * gx + (coordinate(i / w, h) - y) * gy);
          dmap(r, ch) += gain(0, ch) * ds;
          dgain(n, ch) += map(r, ch) * ds;
        }
      }
    });
    gain_grad += dgain.colwise().sum();
  }

  void collect(Parameters<T>& out, const std::string& prefix) {
    out.push_back({prefix + "gain", &gain, &gain_grad, {c}});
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
    nn::Mat<T> softmax, keypoints;  // the spatial softmax's p and keypoints (config keypoints)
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
    if (config_.keypoints) {
      if (h % views() != 0)
        throw shape_error("ConvEncoder: keypoints are per view, but the last map's " + std::to_string(h) +
                          " rows do not split into " + std::to_string(views()) + " views");
      keypoints_ = nn::SpatialSoftmax<T>(h / views(), w, c);
    }
    std::vector<int> widths{h * w * c + keypoint_width()};
    widths.insert(widths.end(), config_.hidden.begin(), config_.hidden.end());
    widths.push_back(config_.dim);
    mlp_ = nn::Mlp<T>(widths, nn::Activation::relu, rng);
  }

  const ConvEncoderConfig& config() const { return config_; }
  std::size_t dim() const { return std::size_t(config_.dim); }
  int input_height() const { return config_.height(); }
  // Square views stacked in a frame: input_height / input when a multiple, else 1.
  int views() const { return input_height() % config_.input == 0 ? input_height() / config_.input : 1; }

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
    const auto& last = tape.post.back();
    const Eigen::Index map_width = images ? last.size() / images : 0;
    if (!config_.keypoints) {
      tape.flat = Eigen::Map<const nn::Mat<T>>(last.data(), images, map_width);
    } else {
      // Each view's part of the map is a block of whole rows: the views are softmaxed as images of their own,
      // and the (images·views) x 2c keypoints read row-major as images x (views·2c).
      keypoints_.forward(tape.pre.back(), images * views(), tape.softmax, tape.keypoints);
      const Eigen::Index points = keypoint_width();
      tape.flat.resize(images, map_width + points);
      tape.flat.leftCols(map_width) = Eigen::Map<const nn::Mat<T>>(last.data(), images, map_width);
      tape.flat.rightCols(points) = Eigen::Map<const nn::Mat<T>>(tape.keypoints.data(), images, points);
    }
    mlp_.forward(tape.flat, f, tape.mlp);
  }

  void backward(tape_type& tape, const nn::Mat<T>& df) {
    const Eigen::Index images = tape.flat.rows();
    mlp_.backward(tape.flat, tape.mlp, df, &tape.grad);
    // tape.grad: images x (h·w·c) -> pixel rows of the last convolution's output.
    tape.upstream.resize(convs_.size());
    tape.dpre.resize(convs_.size());
    tape.grad_patches.resize(convs_.size());
    const auto& last = tape.post.back();
    const Eigen::Index map_width = images ? last.size() / images : 0;
    tape.upstream.back().resize(last.rows(), last.cols());
    Eigen::Map<nn::Mat<T>>(tape.upstream.back().data(), images, map_width) = tape.grad.leftCols(map_width);
    for (std::size_t l = convs_.size(); l-- > 0;) {
      tape.dpre[l] = (tape.pre[l].array() > T(0)).select(tape.upstream[l], T(0));
      if (config_.keypoints && l + 1 == convs_.size()) {  // the keypoints read the last map before its ReLU
        const nn::Mat<T> dpoints = tape.grad.rightCols(keypoint_width());  // contiguous: read as images·views rows
        keypoints_.backward(tape.pre[l], tape.softmax, tape.keypoints,
                            Eigen::Map<const nn::Mat<T>>(dpoints.data(), tape.keypoints.rows(), tape.keypoints.cols()),
                            images * views(), tape.dpre[l]);
      }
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
    if (config_.keypoints) keypoints_.collect(out, prefix + "keypoints.");
    mlp_.collect(out, prefix + "mlp.");
  }

 private:
  // The MLP's keypoint inputs: (x, y) per last-map channel and view.
  int keypoint_width() const { return config_.keypoints ? 2 * config_.channels.back() * views() : 0; }

  ConvEncoderConfig config_;
  std::vector<nn::Conv2d<T>> convs_;
  nn::SpatialSoftmax<T> keypoints_;  // sized when config keypoints
  nn::Mlp<T> mlp_;
};

}  // namespace victor
