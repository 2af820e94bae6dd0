// Dot-product similarity S(a, b) = a·b (CLIP's logits before the scale).
#pragma once

#include <Eigen/Core>

#include "victor/similarity/pairwise.hpp"

namespace victor {

struct Dot : PairwiseFromRows<Dot> {
  template <class A, class B>
  typename A::Scalar operator()(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) const {
    return a.dot(b);
  }
  template <class A, class B, class GA, class GB>
  void gradient(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, GA& ga, GB& gb) const {
    ga = b;
    gb = a;
  }
  template <class A, class B, class Out>
  void pairwise(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, Out& out) const {
    check_width(a.cols(), b.cols());
    out.noalias() = a * b.transpose();
  }
};

}  // namespace victor
