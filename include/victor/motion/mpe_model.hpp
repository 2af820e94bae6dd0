// The Motion Progress Evaluator's network (§4.3 "Architecture"): an image encoder gives the base
// embedding f, a motion head maps f to m and a progress head maps f to p, both compared with text embeddings.
// Optionally the heads, or the motion head alone, also see how f changed over the last few frames
// (MpeHeadConfig::context_lag, progress_context).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "victor/encoders/traits.hpp"
#include "victor/error.hpp"
#include "victor/image.hpp"
#include "victor/nn/mlp.hpp"
#include "victor/tensor.hpp"

namespace victor {

struct MpeHeadConfig {
  std::vector<int> hidden{128};  // hidden widths of each head; {} gives the paper's single FC layer
  nn::Activation activation = nn::Activation::relu;
  // Motion context, beyond the paper (whose heads see one frame, §4.3): with a lag k > 0 the heads see
  // [f_t, f_t - f_{t-k}], so the direction of a movement tells apart motions whose single frames look alike
  // (lifting the block off the table and placing it down there). 0 is the paper's single frame.
  int context_lag = 0;
  // With a context lag: whether the progress head sees [f_t, f_t - f_{t-k}] too. false: it reads f_t alone, as the
  // paper's does, and only the motion head, whose confusions the direction resolves, sees the context.
  bool progress_context = true;
};

// The motion context of frame t of a video: the frame `lag` steps earlier, the video's first where there is none.
// The trainer and progress_scores call it; the streaming evaluator keeps the same rule with its ring buffer of
// recent embeddings (MotionProgressEvaluator::recall_context), since it sees one frame at a time.
constexpr std::size_t context_index(std::size_t t, std::size_t lag) { return t >= lag ? t - lag : 0; }

// A whole video's context frames as MotionProgressModel::forward takes them: empty without a lag.
inline void context_frames(std::span<const ImageView> frames, std::size_t lag, std::vector<ImageView>& out) {
  out.clear();
  if (lag)
    for (std::size_t t = 0; t < frames.size(); ++t) out.push_back(frames[context_index(t, lag)]);
}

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
    std::vector<ImageView> batch;  // the frames, then their context frames
    nn::Mat<T> input;              // with a context: the heads' input [f, f - fc]
  };

  MotionProgressModel() = default;
  // text_dim: width of the language embeddings l^mo that m and p are compared with.
  MotionProgressModel(E encoder, std::size_t text_dim, MpeHeadConfig heads, nn::Rng& rng)
      : encoder_(std::move(encoder)), heads_(std::move(heads)) {
    if (heads_.context_lag < 0)
      throw shape_error("MotionProgressModel: context lag " + std::to_string(heads_.context_lag) + ", expected >= 0");
    motion_head_ = nn::Mlp<T>(widths(text_dim, context_lag() > 0), heads_.activation, rng);
    progress_head_ = nn::Mlp<T>(widths(text_dim, progress_sees_context()), heads_.activation, rng);
  }

  const E& encoder() const { return encoder_; }
  E& encoder() { return encoder_; }
  const MpeHeadConfig& head_config() const { return heads_; }
  std::size_t text_dim() const { return std::size_t(motion_head_.out()); }
  std::size_t base_dim() const { return encoder_.dim(); }

  std::size_t context_lag() const { return std::size_t(heads_.context_lag); }
  bool progress_sees_context() const { return context_lag() && heads_.progress_context; }

  // f, m, p for a batch of frames, recording the tape for backward. With a context lag, `context` holds for
  // every frame its context frame (context_index); without one it is empty.
  void forward(std::span<const ImageView> frames, std::span<const ImageView> context, nn::Mat<T>& f, nn::Mat<T>& m,
               nn::Mat<T>& p, tape_type& tape) const {
    if (context.size() != (context_lag() ? frames.size() : 0))
      throw shape_error("MotionProgressModel: " + std::to_string(context.size()) + " context frames for " +
                        std::to_string(frames.size()) + " frames at context lag " + std::to_string(context_lag()));
    if (!context_lag()) {
      embed(frames, f, tape);
      heads(f, f, m, p, tape);
      return;
    }
    tape.batch.assign(frames.begin(), frames.end());
    tape.batch.insert(tape.batch.end(), context.begin(), context.end());
    nn::Mat<T> both;
    embed(tape.batch, both, tape);
    const Eigen::Index n = Eigen::Index(frames.size());
    f = both.topRows(n);
    const nn::Mat<T> fc = both.bottomRows(n);
    heads(f, fc, m, p, tape);
  }
  void forward(std::span<const ImageView> frames, nn::Mat<T>& f, nn::Mat<T>& m, nn::Mat<T>& p, tape_type& tape) const {
    forward(frames, {}, f, m, p, tape);
  }

  // The base embeddings f of a batch of frames.
  void embed(std::span<const ImageView> frames, nn::Mat<T>& f, tape_type& tape) const {
    if constexpr (trains_encoder) {
      encoder_.forward(frames, f, tape.encoder);
    } else {
      encoder_.encode(frames, tape.encoder);
      f = tape.encoder.template cast<T>();
    }
  }

  // m and p from base embeddings f and, with a context lag, the base embeddings fc of the context frames
  // (ignored without one).
  void heads(const nn::Mat<T>& f, const nn::Mat<T>& fc, nn::Mat<T>& m, nn::Mat<T>& p, tape_type& tape) const {
    if (context_lag()) {
      if (fc.rows() != f.rows() || fc.cols() != f.cols())
        throw shape_error("MotionProgressModel: context embeddings of shape " + std::to_string(fc.rows()) + "x" +
                          std::to_string(fc.cols()) + " for base embeddings " + std::to_string(f.rows()) + "x" +
                          std::to_string(f.cols()));
      tape.input.resize(f.rows(), 2 * f.cols());
      tape.input.leftCols(f.cols()) = f;
      tape.input.rightCols(f.cols()) = f - fc;
    }
    motion_head_.forward(context_lag() ? tape.input : f, m, tape.motion);
    progress_head_.forward(progress_sees_context() ? tape.input : f, p, tape.progress);
  }

  // Accumulates every parameter gradient from dL/df (the direct part, e.g. L_tcn), dL/dm and dL/dp.
  // `df` is overwritten with the total gradient at f.
  void backward(const nn::Mat<T>& f, tape_type& tape, nn::Mat<T>& df, const nn::Mat<T>& dm, const nn::Mat<T>& dp) {
    nn::Mat<T> dx, through;  // the gradients at the motion head's input and at the progress head's
    motion_head_.backward(context_lag() ? tape.input : f, tape.motion, dm, &dx);
    progress_head_.backward(progress_sees_context() ? tape.input : f, tape.progress, dp, &through);
    if (progress_sees_context() || !context_lag())
      dx += through;
    else
      df += through;
    if (!context_lag()) {
      df += dx;
      if constexpr (trains_encoder) encoder_.backward(tape.encoder, df);
      return;
    }
    const Eigen::Index n = f.rows(), d = f.cols();
    df += dx.leftCols(d) + dx.rightCols(d);
    if constexpr (trains_encoder) {
      nn::Mat<T> both(2 * n, d);  // the frames' gradient, then the context frames' (through -fc)
      both.topRows(n) = df;
      both.bottomRows(n) = -dx.rightCols(d);
      encoder_.backward(tape.encoder, both);
    }
  }

  // Names: "encoder.*" (trainable encoders), "motion_head.*", "progress_head.*".
  void collect(nn::Parameters<T>& out) {
    if constexpr (trains_encoder) encoder_.collect(out, "encoder.");
    motion_head_.collect(out, "motion_head.");
    progress_head_.collect(out, "progress_head.");
  }

 private:
  // A head's layer widths; one that sees the context reads [f, f - fc].
  std::vector<int> widths(std::size_t text_dim, bool sees_context) const {
    std::vector<int> w{int(encoder_.dim()) * (sees_context ? 2 : 1)};
    w.insert(w.end(), heads_.hidden.begin(), heads_.hidden.end());
    w.push_back(int(text_dim));
    return w;
  }

  E encoder_;
  MpeHeadConfig heads_;
  nn::Mlp<T> motion_head_, progress_head_;
};

}  // namespace victor
