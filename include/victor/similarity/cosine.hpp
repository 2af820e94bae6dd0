// Cosine similarity S(a, b) = a·b / (||a|| ||b||), with 0 for a zero vector.
#pragma once

#include <Eigen/Core>

#include "victor/similarity/pairwise.hpp"

namespace victor {

struct Cosine : PairwiseFromRows<Cosine> {
  template <class A, class B>
  typename A::Scalar operator()(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) const {
    using Scalar = typename A::Scalar;
    const Scalar n = a.norm() * b.norm();
    return n > Scalar(0) ? a.dot(b) / n : Scalar(0);
  }

  // dS/da = b/(|a||b|) - S a/|a|², symmetric in b.
  template <class A, class B, class GA, class GB>
  void gradient(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, GA& ga, GB& gb) const {
    using Scalar = typename A::Scalar;
    const Scalar na = a.norm(), nb = b.norm();
    if (na == Scalar(0) || nb == Scalar(0)) {
      ga.setZero(a.rows(), a.cols());
      gb.setZero(b.rows(), b.cols());
      return;
    }
    const Scalar s = a.dot(b) / (na * nb);
    ga = b / (na * nb) - s * a / (na * na);
    gb = a / (na * nb) - s * b / (nb * nb);
  }

  template <class A, class B, class Out>
  void pairwise(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, Out& out) const {
    check_width(a.cols(), b.cols());
    out.noalias() = a * b.transpose();
    for (Eigen::Index i = 0; i < out.rows(); ++i)
      for (Eigen::Index j = 0; j < out.cols(); ++j) {
        const auto n = a.row(i).norm() * b.row(j).norm();
        out(i, j) = n > 0 ? out(i, j) / n : 0;
      }
  }
};

}  // namespace victor
