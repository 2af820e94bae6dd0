// CLIP's vision tower (ViT): patch embedding as a GEMM on unfolded patches, class token and positions,
// ln_pre, the residual blocks, ln_post on the class token and the projection to the joint space.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <utility>

#include "victor/encoders/clip/gemm.hpp"
#include "victor/encoders/clip/transformer.hpp"
#include "victor/encoders/clip/weights.hpp"
#include "victor/error.hpp"

namespace victor::clip {

template <GemmBackend G = EigenGemm>
class VisionTower : public Tower<G, VisionWeights> {
  using Tower<G, VisionWeights>::gemm_;
  using Tower<G, VisionWeights>::w_;

 public:
  explicit VisionTower(VisionWeights<> w, G gemm = G()) : Tower<G, VisionWeights>(std::move(w), std::move(gemm)) {}
  std::size_t pixels_per_image() const { return std::size_t(3) * w_.config.image * w_.config.image; }

  // `pixels`: `batch` preprocessed images, each 3 x image x image CHW floats; out: batch x embed.
  void encode(std::span<const float> pixels, Eigen::Index batch, Matrix& out, Workspace& ws) const {
    const VisionConfig& c = w_.config;
    if (pixels.size() != std::size_t(batch) * pixels_per_image())
      throw shape_error("clip vision tower: " + std::to_string(pixels.size()) + " pixel values for " +
                        std::to_string(batch) + " images of 3x" + std::to_string(c.image) + "x" +
                        std::to_string(c.image));
    const Eigen::Index grid = c.grid(), p = c.patch, tokens = c.tokens(), width = c.width;
    const Eigen::Index patches_per_image = grid * grid, patch_size = 3 * p * p;
    const int threads = gemm_.thread_count();

    // Unfold: one row per patch in the conv weight's (channel, y, x) order.
    auto patches = ws.matrix(Workspace::patches, batch * patches_per_image, patch_size);
#pragma omp parallel for num_threads(threads) if (threads > 1)
    for (Eigen::Index row = 0; row < patches.rows(); ++row) {
      const Eigen::Index b = row / patches_per_image, gy = row % patches_per_image / grid, gx = row % grid;
      const float* image = pixels.data() + b * Eigen::Index(pixels_per_image());
      float* dst = patches.row(row).data();
      for (Eigen::Index ch = 0; ch < 3; ++ch)
        for (Eigen::Index ky = 0; ky < p; ++ky, dst += p) {
          const float* src = image + (ch * c.image + gy * p + ky) * c.image + gx * p;
          std::copy(src, src + p, dst);
        }
    }
    auto embedded = ws.matrix(Workspace::embed, patches.rows(), width);
    gemm_.linear(patches, w_.patch_embedding.weight, w_.patch_embedding.bias, embedded);

    auto x = ws.matrix(Workspace::x, batch * tokens, width);
    for (Eigen::Index b = 0; b < batch; ++b) {
      x.row(b * tokens) = w_.class_embedding + w_.positions.row(0);
      x.middleRows(b * tokens + 1, patches_per_image) =
          embedded.middleRows(b * patches_per_image, patches_per_image) + w_.positions.bottomRows(patches_per_image);
    }
    layer_norm(w_.ln_pre, x, x, threads);
    const Sequences seq{batch, tokens, c.heads, false};
    for (const auto& block : w_.blocks) residual_block(gemm_, block, seq, x, ws);

    auto pooled = ws.matrix(Workspace::pooled, batch, width);
    for (Eigen::Index b = 0; b < batch; ++b) pooled.row(b) = x.row(b * tokens);
    layer_norm(w_.ln_post, pooled, pooled, threads);
    out.resize(batch, c.embed);
    gemm_.linear(pooled, w_.projection.weight, w_.projection.bias, out);
  }
};

}  // namespace victor::clip
