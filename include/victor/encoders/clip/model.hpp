// victor::clip::Model: both CLIP towers and the logit scale, plus the adapters that expose the towers
// through victor's ImageEncoder and TextEncoder concepts (the MPE backbone and object-state encoder).
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/concepts.hpp"
#include "victor/encoders/clip/gemm.hpp"
#include "victor/encoders/clip/preprocess.hpp"
#include "victor/encoders/clip/text.hpp"
#include "victor/encoders/clip/tokenizer.hpp"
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

// The vision tower as an ImageEncoder: frames are preprocessed as OpenAI's clip._transform does (Pillow
// bicubic resize, centre crop, normalise), then encoded as one batch; rows L2-normalised unless asked not to.
template <GemmBackend G = EigenGemm>
class VisionEncoder {
 public:
  explicit VisionEncoder(VisionTower<G> tower, bool normalize = true)
      : tower_(std::move(tower)), preprocess_{tower_.config().image}, normalize_(normalize) {}

  std::size_t dim() const { return tower_.dim(); }
  const VisionTower<G>& tower() const { return tower_; }

  void encode(std::span<const ImageView> batch, Matrix& out) const {
    // Per-thread buffers: concurrent calls share nothing, repeated calls reuse them.
    thread_local Workspace ws;
    thread_local std::vector<float> pixels;
    const std::size_t per_image = tower_.pixels_per_image();
    pixels.resize(batch.size() * per_image);
    const std::span<float> all(pixels);  // not `pixels` inside the loop: that would be each worker's own
    const auto n = std::int64_t(batch.size());
#pragma omp parallel for num_threads(tower_.gemm().thread_count()) if (n > 1)
    for (std::int64_t i = 0; i < n; ++i)
      preprocess_(batch[std::size_t(i)], all.subspan(std::size_t(i) * per_image, per_image));
    tower_.encode(all, Eigen::Index(n), out, ws);
    if (normalize_) normalize_rows(out);
  }

 private:
  VisionTower<G> tower_;
  Preprocessor preprocess_;
  bool normalize_;
};

// The text tower as a TextEncoder: OpenAI's BPE tokenizer (start, ids, end, zero padding to the context),
// then one batch; rows L2-normalised unless asked not to.
template <GemmBackend G = EigenGemm>
class TextEncoder {
 public:
  TextEncoder(TextTower<G> tower, Tokenizer tokenizer, bool normalize = true)
      : tower_(std::move(tower)), tokenizer_(std::move(tokenizer)), normalize_(normalize) {}

  std::size_t dim() const { return tower_.dim(); }
  const TextTower<G>& tower() const { return tower_; }
  const Tokenizer& tokenizer() const { return tokenizer_; }

  void encode(std::span<const std::string> texts, Matrix& out) const {
    thread_local Workspace ws;
    thread_local std::vector<int> ids;  // int is the tokenizer's and the tower's std::int32_t
    const std::size_t context = std::size_t(tower_.config().context);
    ids.resize(texts.size() * context);
    for (std::size_t i = 0; i < texts.size(); ++i)
      tokenizer_.tokenize_into(texts[i], std::span<int>(ids.data() + i * context, context));
    tower_.encode(ids, Eigen::Index(texts.size()), out, ws);
    if (normalize_) normalize_rows(out);
  }

 private:
  TextTower<G> tower_;
  Tokenizer tokenizer_;
  bool normalize_;
};

static_assert(victor::ImageEncoder<VisionEncoder<>>);
static_assert(victor::TextEncoder<TextEncoder<>>);

}  // namespace victor::clip
