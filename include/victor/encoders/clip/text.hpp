// CLIP's text tower: token and position embeddings, the residual blocks under a causal mask, ln_final
// and pooling at the end token (the highest id, as OpenAI and HF do for this vocabulary), projection.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>

#include "victor/encoders/clip/gemm.hpp"
#include "victor/encoders/clip/transformer.hpp"
#include "victor/encoders/clip/weights.hpp"
#include "victor/error.hpp"

namespace victor::clip {

template <GemmBackend G = EigenGemm>
class TextTower : public Tower<G, TextWeights> {
  using Tower<G, TextWeights>::gemm_;
  using Tower<G, TextWeights>::w_;

 public:
  explicit TextTower(TextWeights<> w, G gemm = G()) : Tower<G, TextWeights>(std::move(w), std::move(gemm)) {}

  // `ids`: `batch` rows of context() token ids (padded with zeros); out: batch x embed.
  void encode(std::span<const std::int32_t> ids, Eigen::Index batch, Matrix& out, Workspace& ws) const {
    const TextConfig& c = w_.config;
    if (ids.size() != std::size_t(batch) * std::size_t(c.context))
      throw shape_error("clip text tower: " + std::to_string(ids.size()) + " token ids for " + std::to_string(batch) +
                        " texts of context " + std::to_string(c.context));
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (ids[i] < 0 || ids[i] >= c.vocab)
        throw shape_error("clip text tower: token id " + std::to_string(ids[i]) + " at text " +
                          std::to_string(i / std::size_t(c.context)) + ", position " +
                          std::to_string(i % std::size_t(c.context)) + " is outside the vocabulary of " +
                          std::to_string(c.vocab));
    // The causal mask means no token before the end token sees what follows it, so the sequences can stop
    // at the last end token of the batch: exact, and 77 -> ~10 tokens for short prompts.
    auto& end = ws.indices(batch);
    Eigen::Index tokens = 1;
    for (Eigen::Index b = 0; b < batch; ++b) {
      const std::int32_t* row = ids.data() + b * c.context;
      end[std::size_t(b)] = std::max_element(row, row + c.context) - row;
      tokens = std::max(tokens, end[std::size_t(b)] + 1);
    }
    const Eigen::Index width = c.width;
    const int threads = gemm_.thread_count();
    auto x = ws.matrix(Workspace::x, batch * tokens, width);
    for (Eigen::Index b = 0; b < batch; ++b)
      for (Eigen::Index t = 0; t < tokens; ++t)
        x.row(b * tokens + t) = w_.token_embedding.row(ids[std::size_t(b * c.context + t)]) + w_.positions.row(t);
    const Sequences seq{batch, tokens, c.heads, true};
    for (const auto& block : w_.blocks) residual_block(gemm_, block, seq, x, ws);

    // ln_final is row-wise, so applying it to the pooled rows only is the same as to all rows.
    auto pooled = ws.matrix(Workspace::pooled, batch, width);
    for (Eigen::Index b = 0; b < batch; ++b) pooled.row(b) = x.row(b * tokens + end[std::size_t(b)]);
    layer_norm(w_.ln_final, pooled, pooled, threads);
    out.resize(batch, c.embed);
    gemm_.linear(pooled, w_.projection.weight, w_.projection.bias, out);
  }
};

}  // namespace victor::clip
