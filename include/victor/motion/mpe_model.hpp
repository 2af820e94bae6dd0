// The Motion Progress Evaluator's network (§4.3 "Architecture"): an image encoder gives the base
// embedding f, a motion head maps f to m and a progress head maps f to p, both compared with text embeddings.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "victor/encoders/traits.hpp"
#include "victor/nn/mlp.hpp"
#include "victor/tensor.hpp"

namespace victor {

struct MpeHeadConfig {
  std::vector<int> hidden{128};  // hidden widths of each head; {} gives the paper's single FC layer
  nn::Activation activation = nn::Activation::relu;
};

namespace detail {
template <class E, bool = TrainableImageEncoder<E>>
struct encoder_scalar {
  using type = float;
};
template <class E>
struct encoder_scalar<E, true> {
  using type = typename E::scalar_type;
};
// What a forward pass keeps of the encoder: its tape when trainable, its fp32 output when frozen.
template <class E, bool = TrainableImageEncoder<E>>
struct encoder_tape {
  using type = Matrix;
};
template <class E>
struct encoder_tape<E, true> {
  using type = typename E::tape_type;
};
}  // namespace detail

// E: any ImageEncoder; trainable encoders (encoder_traits<E>::trainable) are fitted with the heads.
template <class E, class T = typename detail::encoder_scalar<E>::type>
class MotionProgressModel {
 public:
  using scalar_type = T;
  using encoder_type = E;
  static constexpr bool trains_encoder = encoder_traits<E>::trainable;

  // What one forward pass records: the encoder's tape (trainable encoders only) and the heads' tapes.
  struct tape_type {
    typename detail::encoder_tape<E>::type encoder;
    nn::MlpTape<T> motion, progress;
  };

  MotionProgressModel() = default;
  // text_dim: width of the language embeddings l^mo that m and p are compared with.
  MotionProgressModel(E encoder, std::size_t text_dim, MpeHeadConfig heads, nn::Rng& rng)
      : encoder_(std::move(encoder)), heads_(std::move(heads)) {
    motion_head_ = nn::Mlp<T>(widths(text_dim), heads_.activation, rng);
    progress_head_ = nn::Mlp<T>(widths(text_dim), heads_.activation, rng);
  }

  const E& encoder() const { return encoder_; }
  E& encoder() { return encoder_; }
  const MpeHeadConfig& head_config() const { return heads_; }
  std::size_t text_dim() const { return std::size_t(motion_head_.out()); }
  std::size_t base_dim() const { return encoder_.dim(); }

  // f, m, p for a batch of frames, recording the tape for backward.
  void forward(std::span<const ImageView> frames, nn::Mat<T>& f, nn::Mat<T>& m, nn::Mat<T>& p, tape_type& tape) const {
    if constexpr (trains_encoder) {
      encoder_.forward(frames, f, tape.encoder);
    } else {
      encoder_.encode(frames, tape.encoder);
      f = tape.encoder.template cast<T>();
    }
    motion_head_.forward(f, m, tape.motion);
    progress_head_.forward(f, p, tape.progress);
  }

  // Accumulates every parameter gradient from dL/df (the direct part, e.g. L_tcn), dL/dm and dL/dp.
  // `df` is overwritten with the total gradient at f.
  void backward(const nn::Mat<T>& f, tape_type& tape, nn::Mat<T>& df, const nn::Mat<T>& dm, const nn::Mat<T>& dp) {
    nn::Mat<T> through;
    motion_head_.backward(f, tape.motion, dm, &through);
    df += through;
    progress_head_.backward(f, tape.progress, dp, &through);
    df += through;
    if constexpr (trains_encoder) encoder_.backward(tape.encoder, df);
  }

  // Names: "encoder.*" (trainable encoders), "motion_head.*", "progress_head.*".
  void collect(nn::Parameters<T>& out) {
    if constexpr (trains_encoder) encoder_.collect(out, "encoder.");
    motion_head_.collect(out, "motion_head.");
    progress_head_.collect(out, "progress_head.");
  }

 private:
  std::vector<int> widths(std::size_t text_dim) const {
    std::vector<int> w{int(encoder_.dim())};
    w.insert(w.end(), heads_.hidden.begin(), heads_.hidden.end());
    w.push_back(int(text_dim));
    return w;
  }

  E encoder_;
  MpeHeadConfig heads_;
  nn::Mlp<T> motion_head_, progress_head_;
};

}  // namespace victor
