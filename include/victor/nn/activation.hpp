// Element-wise activations with their derivatives, chosen at run time so a network's shape is data.
#pragma once

#include <cmath>
#include <string>
#include <string_view>

#include "victor/error.hpp"
#include "victor/nn/parameter.hpp"

namespace victor::nn {

enum class Activation { relu, tanh, gelu, identity };

inline Activation parse_activation(std::string_view name) {
  if (name == "relu") return Activation::relu;
  if (name == "tanh") return Activation::tanh;
  if (name == "gelu") return Activation::gelu;
  if (name == "identity") return Activation::identity;
  throw parse_error("activation: unknown name \"" + std::string(name) + "\"; allowed: relu, tanh, gelu, identity");
}

// a = act(h), element-wise. GELU is the exact erf form (torch.nn.GELU's default).
template <class T>
void activate(Activation act, const Mat<T>& h, Mat<T>& a) {
  switch (act) {
    case Activation::relu: a = h.cwiseMax(T(0)); break;
    case Activation::tanh: a = h.array().tanh(); break;
    case Activation::gelu:
      a = h.unaryExpr([](T x) { return T(0.5) * x * (T(1) + std::erf(x * T(0.70710678118654752))); });
      break;
    case Activation::identity: a = h; break;
  }
}

// dh = da ⊙ act'(h), given the pre-activation h and the activation a = act(h).
template <class T>
void activate_backward(Activation act, const Mat<T>& h, const Mat<T>& a, const Mat<T>& da, Mat<T>& dh) {
  switch (act) {
    case Activation::relu: dh = (h.array() > T(0)).select(da, T(0)); break;
    case Activation::tanh: dh = da.array() * (T(1) - a.array().square()); break;
    case Activation::gelu:
      dh = da.binaryExpr(h, [](T g, T x) {
        const T cdf = T(0.5) * (T(1) + std::erf(x * T(0.70710678118654752)));
        const T pdf = std::exp(T(-0.5) * x * x) * T(0.39894228040143268);
        return g * (cdf + x * pdf);
      });
      break;
    case Activation::identity: dh = da; break;
  }
}

}  // namespace victor::nn
