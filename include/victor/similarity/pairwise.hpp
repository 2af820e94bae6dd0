// Row-wise and all-pairs forms of a similarity defined on two row vectors (CRTP base).
#pragma once

#include "victor/tensor.hpp"

#include <Eigen/Core>

#include "victor/error.hpp"

namespace victor {

template <class Derived>
struct PairwiseFromRows {
  // out_i = S(a_i, b_i)
  template <class A, class B, class Out>
  void rowwise(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, Out& out) const {
    check_width(a.cols(), b.cols());
    if (a.rows() != b.rows()) throw shape_error("similarity rowwise: " + std::to_string(a.rows()) + " rows vs " +
                                                std::to_string(b.rows()) + " rows");
    out.resize(a.rows());
    for (Eigen::Index i = 0; i < a.rows(); ++i) out(i) = self()(a.row(i), b.row(i));
  }
  // out_ij = S(a_i, b_j); derived classes replace this with a GEMM form where one exists.
  template <class A, class B, class Out>
  void pairwise(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, Out& out) const {
    check_width(a.cols(), b.cols());
    out.resize(a.rows(), b.rows());
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      for (Eigen::Index j = 0; j < b.rows(); ++j) out(i, j) = self()(a.row(i), b.row(j));
  }

 protected:
  static void check_width(Eigen::Index a, Eigen::Index b) {
    if (a != b) throw shape_error("similarity: embeddings of width " + std::to_string(a) + " and " +
                                  std::to_string(b) + " cannot be compared");
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace victor
