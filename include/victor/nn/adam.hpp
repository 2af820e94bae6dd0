// Adam exactly as torch.optim.Adam (1.13, amsgrad off) computes it, with either PyTorch's L2 weight
// decay (added to the gradient) or AdamW's decoupled decay; the moments live in a separate state.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "victor/error.hpp"
#include "victor/nn/parameter.hpp"

namespace victor::nn {

// Per-run optimiser state: the step count and the first and second moments of every parameter.
template <class T>
struct AdamState {
  std::int64_t step = 0;
  std::vector<Mat<T>> m, v;
};

struct Adam {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  double weight_decay = 0;
  bool decoupled = false;  // false: torch.optim.Adam (g += wd·θ); true: torch.optim.AdamW (θ *= 1 - lr·wd)

  template <class T>
  AdamState<T> make_state(const Parameters<T>& params) const {
    AdamState<T> s;
    for (const auto& p : params) {
      s.m.push_back(Mat<T>::Zero(p.value->rows(), p.value->cols()));
      s.v.push_back(Mat<T>::Zero(p.value->rows(), p.value->cols()));
    }
    return s;
  }

  // One step: t += 1; g' = g (+ wd·θ); m = β1 m + (1-β1) g'; v = β2 v + (1-β2) g'²;
  // θ -= (lr / (1-β1^t)) · m / (sqrt(v) / sqrt(1-β2^t) + eps).
  template <class T>
  void update(const Parameters<T>& params, AdamState<T>& s) const {
    if (s.m.size() != params.size()) throw shape_error("Adam: state holds " + std::to_string(s.m.size()) +
                                                       " tensors, the model has " + std::to_string(params.size()));
    ++s.step;
    const T b1 = T(beta1), b2 = T(beta2);
    const T bc1 = T(1) - T(std::pow(beta1, double(s.step)));
    const T bc2_sqrt = T(std::sqrt(1 - std::pow(beta2, double(s.step))));
    const T step_size = T(lr) / bc1;
    for (std::size_t i = 0; i < params.size(); ++i) {
      auto& theta = *params[i].value;
      const auto& g = *params[i].grad;
      if (s.m[i].rows() != theta.rows() || s.m[i].cols() != theta.cols())
        throw shape_error("Adam: state of \"" + params[i].name + "\" does not match its parameter's shape");
      if (decoupled) theta *= T(1) - T(lr * weight_decay);
      if (!decoupled && weight_decay != 0) {
        const auto grad = (g + T(weight_decay) * theta).eval();
        moments(grad, s.m[i], s.v[i], b1, b2);
      } else {
        moments(g, s.m[i], s.v[i], b1, b2);
      }
      theta.array() -= step_size * s.m[i].array() / (s.v[i].array().sqrt() / bc2_sqrt + T(eps));
    }
  }

 private:
  template <class G, class T>
  static void moments(const G& g, Mat<T>& m, Mat<T>& v, T b1, T b2) {
    m = b1 * m + (T(1) - b1) * g;
    v = b2 * v + (T(1) - b2) * g.cwiseProduct(g);
  }
};

}  // namespace victor::nn
