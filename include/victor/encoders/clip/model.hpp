// victor::clip::Model: both CLIP towers and the logit scale, plus the adapters that expose the towers
// through victor's ImageEncoder and TextEncoder concepts (the MPE backbone and object-state encoder).
#pragma once

#include <cmath>
#include <utility>

#include "victor/encoders/clip/gemm.hpp"
#include "victor/encoders/clip/text.hpp"
#include "victor/encoders/clip/transformer.hpp"
#include "victor/encoders/clip/vision.hpp"
#include "victor/encoders/clip/weights.hpp"
#include "victor/error.hpp"
#include "victor/tensor.hpp"

namespace victor::clip {

// Divides each row by its L2 norm (CLIP's `x / x.norm(dim=-1, keepdim=True)`).
inline void normalize_rows(MatrixRef m) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) m.row(r) /= m.row(r).norm();
}

template <GemmBackend G = EigenGemm>
class Model {
 public:
  explicit Model(Weights<> w, G gemm = G())
      : vision(std::move(w.vision), gemm), text(std::move(w.text), gemm), logit_scale(w.logit_scale) {}

  // exp(logit_scale) * cos(image_i, text_j): CLIP's logits_per_image.
  void logits(const Matrix& image_embeddings, const Matrix& text_embeddings, Matrix& out) const {
    if (image_embeddings.cols() != text_embeddings.cols())
      throw shape_error("clip logits: image embeddings have " + std::to_string(image_embeddings.cols()) +
                        " columns, text embeddings " + std::to_string(text_embeddings.cols()));
    Matrix a = image_embeddings, b = text_embeddings;
    normalize_rows(a);
    normalize_rows(b);
    out.noalias() = std::exp(logit_scale) * a * b.transpose();
  }

  VisionTower<G> vision;
  TextTower<G> text;
  float logit_scale;
};

}  // namespace victor::clip
