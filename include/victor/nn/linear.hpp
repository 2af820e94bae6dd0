// A fully connected layer y = x W^T + b with its analytic backward pass; W is [out, in] as in PyTorch.
#pragma once

#include <cmath>
#include <string>

#include "victor/error.hpp"
#include "victor/nn/parameter.hpp"
#include "victor/nn/random.hpp"

namespace victor::nn {

template <class T>
struct Linear {
  Mat<T> weight;  // [out, in]
  Mat<T> bias;    // [1, out]
  Mat<T> weight_grad;
  Mat<T> bias_grad;

  Linear() = default;
  // PyTorch's default initialisation (see random.hpp), drawn from `rng`.
  Linear(int in, int out, Rng& rng) : weight(out, in), bias(1, out) {
    if (in <= 0 || out <= 0)
      throw shape_error("Linear: widths must be positive, got in=" + std::to_string(in) + " out=" + std::to_string(out));
    const double bound = 1.0 / std::sqrt(double(in));
    fill_uniform(weight, bound, rng);
    fill_uniform(bias, bound, rng);
    weight_grad.setZero(out, in);
    bias_grad.setZero(1, out);
  }

  int in() const { return int(weight.cols()); }
  int out() const { return int(weight.rows()); }

  // y (rows x out) = x (rows x in) W^T + b.
  template <class X>
  void forward(const Eigen::MatrixBase<X>& x, Mat<T>& y) const {
    if (x.cols() != weight.cols())
      throw shape_error("Linear: input has " + std::to_string(x.cols()) + " features, expected " +
                        std::to_string(weight.cols()));
    y.noalias() = x * weight.transpose();
    y.rowwise() += bias.row(0);
  }

  // Accumulates dL/dW += dy^T x and dL/db += sum of dy rows; writes dL/dx = dy W when `dx` is given.
  template <class X>
  void backward(const Eigen::MatrixBase<X>& x, const Mat<T>& dy, Mat<T>* dx) {
    weight_grad.noalias() += dy.transpose() * x;
    bias_grad += dy.colwise().sum();
    if (dx) dx->noalias() = dy * weight;
  }

  void collect(Parameters<T>& out, const std::string& prefix) {
    out.push_back({prefix + "weight", &weight, &weight_grad, {weight.rows(), weight.cols()}});
    out.push_back({prefix + "bias", &bias, &bias_grad, {bias.cols()}});
  }
};

}  // namespace victor::nn
