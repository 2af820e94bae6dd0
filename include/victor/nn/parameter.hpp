// Named views of trainable tensors and their gradients, shared by the optimiser and checkpoints.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace victor::nn {

// Row-major like victor::Matrix, on any scalar (float to train, double for gradient checks).
template <class T>
using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One trainable tensor: where its value and gradient live, and its checkpoint shape
// (PyTorch's: [out, in] for a weight, [out] for a bias). The pointers stay valid as long as the
// module they came from is neither moved nor destroyed.
template <class T>
struct Parameter {
  std::string name;
  Mat<T>* value = nullptr;
  Mat<T>* grad = nullptr;
  std::vector<std::int64_t> shape;
};

template <class T>
using Parameters = std::vector<Parameter<T>>;

template <class T>
void zero_grad(const Parameters<T>& params) {
  for (const auto& p : params) p.grad->setZero();
}

// Scales all gradients so that their joint L2 norm is at most `max_norm` (torch.nn.utils.clip_grad_norm_);
// returns the norm before clipping.
template <class T>
T clip_grad_norm(const Parameters<T>& params, T max_norm) {
  T sq = 0;
  for (const auto& p : params) sq += p.grad->squaredNorm();
  const T norm = std::sqrt(sq);
  if (norm > max_norm) {
    const T scale = max_norm / (norm + T(1e-6));
    for (const auto& p : params) *p.grad *= scale;
  }
  return norm;
}

template <class T>
std::size_t parameter_count(const Parameters<T>& params) {
  std::size_t n = 0;
  for (const auto& p : params) n += std::size_t(p.value->size());
  return n;
}

}  // namespace victor::nn
