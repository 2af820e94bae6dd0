// A multi-layer perceptron of configurable widths: Linear layers with an activation between them
// (none after the last unless asked), with a tape that records what the backward pass needs.
#pragma once

#include <string>
#include <vector>

#include "victor/error.hpp"
#include "victor/nn/activation.hpp"
#include "victor/nn/linear.hpp"

namespace victor::nn {

// The activations of one forward pass; reused across calls as scratch (no allocation once sized).
template <class T>
struct MlpTape {
  std::vector<Mat<T>> pre;   // pre-activation of each layer
  std::vector<Mat<T>> post;  // activation of each layer (the next layer's input)
  Mat<T> grad_a, grad_h;     // backward scratch
};

template <class T>
class Mlp {
 public:
  Mlp() = default;
  // widths = {in, hidden..., out}; at least {in, out}.
  Mlp(const std::vector<int>& widths, Activation act, Rng& rng, bool activate_output = false)
      : activation_(act), activate_output_(activate_output) {
    if (widths.size() < 2) throw shape_error("Mlp: needs at least an input and an output width");
    for (std::size_t i = 0; i + 1 < widths.size(); ++i) layers_.emplace_back(widths[i], widths[i + 1], rng);
  }

  int in() const { return layers_.front().in(); }
  int out() const { return layers_.back().out(); }
  std::size_t depth() const { return layers_.size(); }
  Linear<T>& layer(std::size_t i) { return layers_[i]; }
  const Linear<T>& layer(std::size_t i) const { return layers_[i]; }

  // y = mlp(x); the tape keeps what backward needs. Const: one network, many tapes, many threads.
  template <class X>
  void forward(const Eigen::MatrixBase<X>& x, Mat<T>& y, MlpTape<T>& tape) const {
    const std::size_t n = layers_.size();
    tape.pre.resize(n);
    tape.post.resize(n);
    for (std::size_t l = 0; l < n; ++l) {
      if (l == 0) layers_[0].forward(x, tape.pre[0]);
      else layers_[l].forward(tape.post[l - 1], tape.pre[l]);
      activate(layer_activation(l), tape.pre[l], tape.post[l]);
    }
    y = tape.post[n - 1];
  }

  // Accumulates parameter gradients from dL/dy; writes dL/dx when `dx` is given. `x` is the forward input.
  template <class X>
  void backward(const Eigen::MatrixBase<X>& x, MlpTape<T>& tape, const Mat<T>& dy, Mat<T>* dx) {
    tape.grad_a = dy;
    for (std::size_t l = layers_.size(); l-- > 0;) {
      activate_backward(layer_activation(l), tape.pre[l], tape.post[l], tape.grad_a, tape.grad_h);
      Mat<T>* down = l > 0 ? &tape.grad_a : dx;
      if (l > 0) layers_[l].backward(tape.post[l - 1], tape.grad_h, down);
      else layers_[0].backward(x, tape.grad_h, down);
    }
  }

  // Names are prefix + "<layer>.weight"/"<layer>.bias", like a torch.nn.Sequential of Linear layers.
  void collect(Parameters<T>& out, const std::string& prefix) {
    for (std::size_t l = 0; l < layers_.size(); ++l) layers_[l].collect(out, prefix + std::to_string(l) + ".");
  }

 private:
  Activation layer_activation(std::size_t l) const {
    return (l + 1 < layers_.size() || activate_output_) ? activation_ : Activation::identity;
  }

  std::vector<Linear<T>> layers_;
  Activation activation_ = Activation::relu;
  bool activate_output_ = false;
};

}  // namespace victor::nn
