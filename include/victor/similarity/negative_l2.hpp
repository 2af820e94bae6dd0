// The paper's similarity: S(a, b) = -||a - b||_2 (§4.3, "we utilize the negative L2 distance").
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "victor/similarity/pairwise.hpp"

namespace victor {

struct NegativeL2 : PairwiseFromRows<NegativeL2> {
  template <class A, class B>
  typename A::Scalar operator()(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) const {
    return -(a - b).norm();
  }

  // dS/da = -(a - b) / ||a - b||, dS/db = -dS/da; at a == b the subgradient 0 is used.
  template <class A, class B, class GA, class GB>
  void gradient(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, GA& ga, GB& gb) const {
    using Scalar = typename A::Scalar;
    const Scalar d = (a - b).norm();
    if (d > Scalar(0)) ga = -(a - b) / d;
    else ga.setZero(a.rows(), a.cols());
    gb = -ga;
  }

  // All pairs through ||a||² + ||b||² - 2 a·b, one GEMM; clamped at 0 against rounding.
  template <class A, class B, class Out>
  void pairwise(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, Out& out) const {
    check_width(a.cols(), b.cols());
    out.noalias() = a * b.transpose();
    out *= -2;
    out.colwise() += a.rowwise().squaredNorm();
    out.rowwise() += b.rowwise().squaredNorm().transpose();
    out = -out.cwiseMax(0).cwiseSqrt();
  }
};

}  // namespace victor
