// The matrix-multiply backend of the CLIP forward pass as a policy: the GemmBackend contract and
// EigenGemm, fp32 on Eigen's GEMM kernel with per-thread packing buffers and its own split over threads.
#pragma once

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <new>
#include <utility>
#include <vector>

#include <Eigen/Core>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "victor/tensor.hpp"

namespace victor::clip {

// What the model needs from a backend. A bf16/AMX backend supplies its own `weight_type` (packed once by
// `prepare` at load time) and the same operations; the model code does not change.
template <class G>
concept GemmBackend = std::copyable<G> && requires(const G& g, Matrix w, const typename G::weight_type& pw,
                                                   ConstMatrixRef a, ConstMatrixRef b, const RowVector& bias,
                                                   MatrixRef y, float alpha) {
  // a checkpoint weight [out, in] turned into the backend's form
  { g.prepare(std::move(w)) } -> std::same_as<typename G::weight_type>;
  // threads the model may use for its own element-wise loops and attention heads
  { g.thread_count() } -> std::convertible_to<int>;
  // y = a W^T + bias (bias may be empty), multithreaded
  g.linear(a, pw, bias, y);
  // y += a W^T + bias: the residual connection fused into the GEMM
  g.linear_add(a, pw, bias, y);
  // y = alpha a b^T and y = a b on activations, single-threaded (called per attention head)
  g.product_nt(a, b, alpha, y);
  g.product_nn(a, b, y);
};

namespace detail {

// Cache-line aligned storage through operator new (so allocation counters and sanitizers see it).
template <class T>
struct CacheAligned {
  using value_type = T;
  CacheAligned() = default;
  template <class U>
  CacheAligned(const CacheAligned<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{64})); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t{64}); }
  friend bool operator==(const CacheAligned&, const CacheAligned&) { return true; }
};

using AlignedBuffer = std::vector<float, CacheAligned<float>>;

inline int thread_index() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

inline int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

inline int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

// Packing buffers that live as long as their thread: Eigen's own products allocate them per call.
struct Packing {
  AlignedBuffer lhs, rhs;
};
inline Packing& thread_packing() {
  thread_local Packing p;
  return p;
}

inline float* grown(AlignedBuffer& b, Eigen::Index n) {
  if (Eigen::Index(b.size()) < n) b.resize(std::size_t(n));
  return b.data();
}

// Eigen's cache blocking for an (m, n, k) column-major product, pointed at this thread's buffers.
class PersistentBlocking : public Eigen::internal::level3_blocking<float, float> {
 public:
  PersistentBlocking(Eigen::Index m, Eigen::Index n, Eigen::Index k) {
    this->m_mc = m;
    this->m_nc = n;
    this->m_kc = k;
    Eigen::internal::computeProductBlockingSizes<float, float, 1, Eigen::Index>(this->m_kc, this->m_mc, this->m_nc, 1);
    Packing& p = thread_packing();
    this->m_blockA = grown(p.lhs, this->m_mc * this->m_kc);
    this->m_blockB = grown(p.rhs, this->m_kc * this->m_nc);
  }
};

// c (row-major, rows ldc apart) += alpha a b, with a M x K and b K x N in the given storage orders.
template <int OrderA, int OrderB>
void gemm(Eigen::Index m, Eigen::Index n, Eigen::Index k, const float* a, Eigen::Index lda, const float* b,
          Eigen::Index ldb, float* c, Eigen::Index ldc, float alpha) {
  if (m == 0 || n == 0 || k == 0) return;
  PersistentBlocking blocking(n, m, k);  // a row-major product runs as the transposed column-major one
  Eigen::internal::general_matrix_matrix_product<Eigen::Index, float, OrderA, false, float, OrderB, false,
                                                 Eigen::RowMajor, 1>::run(m, n, k, a, lda, b, ldb, c, 1, ldc, alpha,
                                                                          blocking, nullptr);
}

}  // namespace detail

// fp32 GEMM on Eigen's kernel. Each thread computes a slice of the output features against the whole
// input, so threads share nothing and every packing buffer is reused from call to call.
class EigenGemm {
 public:
  using weight_type = Matrix;  // the checkpoint's [out, in] fp32 matrix as is

  // 0 threads means all OpenMP threads.
  explicit EigenGemm(int threads = 0) : threads_(threads) {}

  Matrix prepare(Matrix w) const { return w; }
  int thread_count() const { return threads_ > 0 ? threads_ : detail::max_threads(); }

  void linear(ConstMatrixRef a, const Matrix& w, const RowVector& bias, MatrixRef y) const {
    linear_impl(a, w, bias, y, false);
  }
  void linear_add(ConstMatrixRef a, const Matrix& w, const RowVector& bias, MatrixRef y) const {
    linear_impl(a, w, bias, y, true);
  }

  void product_nt(ConstMatrixRef a, ConstMatrixRef b, float alpha, MatrixRef y) const {
    y.setZero();
    detail::gemm<Eigen::RowMajor, Eigen::ColMajor>(a.rows(), b.rows(), a.cols(), a.data(), a.outerStride(), b.data(),
                                                   b.outerStride(), y.data(), y.outerStride(), alpha);
  }
  void product_nn(ConstMatrixRef a, ConstMatrixRef b, MatrixRef y) const {
    y.setZero();
    detail::gemm<Eigen::RowMajor, Eigen::RowMajor>(a.rows(), b.cols(), a.cols(), a.data(), a.outerStride(), b.data(),
                                                   b.outerStride(), y.data(), y.outerStride(), 1.0f);
  }

 private:
  void linear_impl(ConstMatrixRef a, const Matrix& w, const RowVector& bias, MatrixRef y, bool accumulate) const {
    const Eigen::Index m = a.rows(), n = w.rows(), k = w.cols();
    eigen_assert(a.cols() == k && y.rows() == m && y.cols() == n && (bias.size() == 0 || bias.size() == n));
    // Below ~1 M multiply-adds a second thread costs more than it saves.
    const int threads = double(m) * double(n) * double(k) < 1e6 ? 1 : thread_count();
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
      // Output features split in multiples of 16 (a whole AVX-512 register of floats).
      const Eigen::Index parts = detail::team_size(), part = detail::thread_index();
      const Eigen::Index chunk = (n / parts + 15) / 16 * 16;
      const Eigen::Index c0 = std::min(n, part * chunk);
      const Eigen::Index c1 = part + 1 == parts ? n : std::min(n, c0 + chunk);
      auto slice = y.middleCols(c0, c1 - c0);
      if (bias.size() == 0) {
        if (!accumulate) slice.setZero();
      } else {
        for (Eigen::Index r = 0; r < m; ++r) {
          if (accumulate)
            slice.row(r) += bias.segment(c0, c1 - c0);
          else
            slice.row(r) = bias.segment(c0, c1 - c0);
        }
      }
      detail::gemm<Eigen::RowMajor, Eigen::ColMajor>(m, c1 - c0, k, a.data(), a.outerStride(), w.data() + c0 * k, k,
                                                     y.data() + c0, y.outerStride(), 1.0f);
    }
  }

  int threads_;
};

static_assert(GemmBackend<EigenGemm>);

}  // namespace victor::clip
