// The CLIP transformer: LayerNorm, QuickGELU and the pre-LN residual attention block (multi-head
// attention, optional causal mask) over a batch of token sequences stacked as (items * tokens) x width.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "victor/encoders/clip/config.hpp"
#include "victor/encoders/clip/gemm.hpp"
#include "victor/encoders/clip/weights.hpp"
#include "victor/tensor.hpp"

namespace victor::clip {

// Activation buffers reused across calls: each slot only grows, so a second call with the same batch
// size allocates nothing. One workspace per calling thread.
class Workspace {
 public:
  enum Slot { x, h, qkv, attn, mlp, scores, patches, embed, pooled, slot_count };

  Eigen::Map<Matrix> matrix(Slot s, Eigen::Index rows, Eigen::Index cols) {
    return {detail::grown(buffers_[s], rows * cols), rows, cols};
  }
  // Integer scratch (e.g. the end-token positions of a text batch).
  std::vector<Eigen::Index>& indices(Eigen::Index n) {
    if (Eigen::Index(indices_.size()) < n) indices_.resize(std::size_t(n));
    return indices_;
  }

 private:
  std::array<detail::AlignedBuffer, slot_count> buffers_;
  std::vector<Eigen::Index> indices_;
};

// Row-wise LayerNorm (biased variance, eps 1e-5); `y` may alias `x`.
inline void layer_norm(const LayerNorm& p, ConstMatrixRef x, MatrixRef y, int threads) {
  const Eigen::Index rows = x.rows();
  const float n = float(x.cols());
#pragma omp parallel for num_threads(threads) if (threads > 1 && rows > 8)
  for (Eigen::Index r = 0; r < rows; ++r) {
    const float mean = x.row(r).sum() / n;
    y.row(r).array() = x.row(r).array() - mean;
    const float inv_std = 1.0f / std::sqrt(y.row(r).squaredNorm() / n + layer_norm_eps);
    y.row(r).array() = y.row(r).array() * inv_std * p.weight.array() + p.bias.array();
  }
}

// QuickGELU, CLIP's activation: x * sigmoid(1.702 x).
inline void quick_gelu(MatrixRef x, int threads) {
  const Eigen::Index rows = x.rows();
#pragma omp parallel for num_threads(threads) if (threads > 1 && rows > 8)
  for (Eigen::Index r = 0; r < rows; ++r) x.row(r).array() = x.row(r).array() / (1.0f + (-1.702f * x.row(r).array()).exp());
}

// In-place softmax of each row over its first `valid(r)` entries; the rest (masked) become 0.
template <class Valid>
void softmax_rows(MatrixRef s, const Valid& valid) {
  for (Eigen::Index r = 0; r < s.rows(); ++r) {
    const Eigen::Index n = valid(r);
    auto row = s.row(r).head(n).array();
    row = (row - row.maxCoeff()).exp();
    row /= row.sum();
    s.row(r).tail(s.cols() - n).setZero();
  }
}

// How a stacked batch is laid out for attention.
struct Sequences {
  Eigen::Index items;   // independent sequences
  Eigen::Index tokens;  // tokens per sequence
  int heads;
  bool causal;  // token t attends to tokens <= t only (the text tower)
};

// x <- x + MHA(ln_1(x)); x <- x + MLP(ln_2(x)), the pre-LN residual block of CLIP's transformer.
template <GemmBackend G>
void residual_block(const G& gemm, const Block<typename G::weight_type>& p, const Sequences& seq, MatrixRef x,
                    Workspace& ws) {
  const Eigen::Index rows = x.rows(), width = x.cols(), t = seq.tokens;
  const Eigen::Index head_dim = width / seq.heads;
  const int threads = gemm.thread_count();

  auto h = ws.matrix(Workspace::h, rows, width);
  layer_norm(p.ln_1, x, h, threads);
  auto qkv = ws.matrix(Workspace::qkv, rows, 3 * width);
  gemm.linear(h, p.in_proj.weight, p.in_proj.bias, qkv);

  // Heads of all items in parallel; each thread owns a t x t block of scores.
  auto attn = ws.matrix(Workspace::attn, rows, width);
  auto scores = ws.matrix(Workspace::scores, threads * t, t);
  const float scale = float(1.0 / std::sqrt(double(head_dim)));
  const Eigen::Index pairs = seq.items * seq.heads;
#pragma omp parallel for num_threads(threads) if (threads > 1 && pairs > 1) schedule(static)
  for (Eigen::Index job = 0; job < pairs; ++job) {
    const Eigen::Index item = job / seq.heads, head = job % seq.heads;
    const auto q = qkv.block(item * t, head * head_dim, t, head_dim);
    const auto k = qkv.block(item * t, width + head * head_dim, t, head_dim);
    const auto v = qkv.block(item * t, 2 * width + head * head_dim, t, head_dim);
    auto s = scores.middleRows(detail::thread_index() * t, t);
    gemm.product_nt(q, k, scale, s);
    if (seq.causal)
      softmax_rows(s, [](Eigen::Index r) { return r + 1; });
    else
      softmax_rows(s, [t](Eigen::Index) { return t; });
    gemm.product_nn(s, v, attn.block(item * t, head * head_dim, t, head_dim));
  }
  gemm.linear_add(attn, p.out_proj.weight, p.out_proj.bias, x);

  layer_norm(p.ln_2, x, h, threads);
  auto mlp = ws.matrix(Workspace::mlp, rows, 4 * width);
  gemm.linear(h, p.fc.weight, p.fc.bias, mlp);
  quick_gelu(mlp, threads);
  gemm.linear_add(mlp, p.proj.weight, p.proj.bias, x);
}

// What both towers hold: the backend and the weights in the backend's form (packed once, at construction).
template <GemmBackend G, template <class> class Params>
class Tower {
 public:
  Tower(Params<Matrix> w, G gemm)
      : gemm_(std::move(gemm)), w_(prepare_weights(std::move(w), [this](Matrix m) { return gemm_.prepare(std::move(m)); })) {}

  const auto& config() const { return w_.config; }
  std::size_t dim() const { return std::size_t(w_.config.embed); }  // the joint embedding width
  const G& gemm() const { return gemm_; }

 protected:
  G gemm_;
  Params<typename G::weight_type> w_;
};

}  // namespace victor::clip
