// The object-state classifier P(L^c | D(o, c)) of the stage detector (§4.2, Appendix D.2): features of the
// crop inside an object's box and the text features of each candidate state description feed an MLP that
// scores their relevance; trained with binary cross-entropy, it predicts argmax over the object's states.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "victor/concepts.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/knowledge/schema.hpp"
#include "victor/motion/training_video.hpp"
#include "victor/nn/adam.hpp"
#include "victor/nn/checkpoint.hpp"
#include "victor/nn/progress_bar.hpp"
#include "victor/stage/crop.hpp"

namespace victor {

struct StateClassifierConfig {
  int crop = 16;        // crops are resized to crop x crop
  float margin = 0.5f;  // context around the box, as a fraction of its size on each side
  std::vector<int> encoder_hidden{64};
  int features = 32;  // width of the crop features
  std::vector<int> relevance_hidden{64};
  // Beyond the paper: also feed the box's corners (relative to the frame) to the relevance MLP, since
  // resizing a crop hides its size, e.g. how far a drawer sticks out.
  bool box_features = true;
};

// One labelled crop: object `object` of `frame` lies in `box` and is in state `state`.
struct StateSample {
  ImageView frame;
  Box box;
  ObjectId object = 0;
  StateId state = 0;
};

template <class T = float>
class StateClassifier {
 public:
  using scalar_type = T;

  // Scratch of one batch: crop pixels, crop features, relevance inputs and the networks' tapes.
  struct workspace_type {
    nn::Mat<T> pixels, features, input, logits, d_logits, d_input, d_features;
    typename PixelEncoder<T>::tape_type encoder;
    nn::MlpTape<T> relevance;
    std::vector<int> first;  // first relevance row of each crop
  };

  StateClassifier() = default;
  // The text embedding of every state description of every object is computed once, here.
  template <TextEncoder Text>
  StateClassifier(const Schema& schema, const Text& text, StateClassifierConfig config, nn::Rng& rng)
      : config_(std::move(config)),
        encoder_({.input = config_.crop, .hidden = config_.encoder_hidden, .dim = config_.features}, rng) {
    for (const auto& o : schema.objects) {
      Matrix e;
      text.encode(o.states, e);
      state_text_.push_back(e.template cast<T>());
    }
    std::vector<int> widths{config_.features + geometry_width() + int(text.dim())};
    widths.insert(widths.end(), config_.relevance_hidden.begin(), config_.relevance_hidden.end());
    widths.push_back(1);
    relevance_ = nn::Mlp<T>(widths, nn::Activation::relu, rng);
  }

  const StateClassifierConfig& config() const { return config_; }
  std::size_t object_count() const { return state_text_.size(); }
  std::size_t state_count(ObjectId c) const { return std::size_t(state_text_.at(std::size_t(c)).rows()); }

  // Relevance logits of every candidate state of every sample, recorded for backward: sample s's logits are
  // ws.logits rows ws.first[s] .. ws.first[s] + state_count(object) - 1.
  void forward(std::span<const StateSample> samples, workspace_type& ws) const {
    const int side = config_.crop;
    ws.pixels.resize(Eigen::Index(samples.size()), Eigen::Index(side) * side * 3);
    ws.first.clear();
    int rows = 0;
    for (std::size_t s = 0; s < samples.size(); ++s) {
      const auto& x = samples[s];
      if (x.object < 0 || std::size_t(x.object) >= state_text_.size())
        throw shape_error("StateClassifier: object " + std::to_string(x.object) + " is not in the schema (" +
                          std::to_string(state_text_.size()) + " objects)");
      crop_resize(x.frame, with_margin(x.box, config_.margin, x.frame), side, side, ws.pixels.row(Eigen::Index(s)).data());
      ws.first.push_back(rows);
      rows += int(state_count(x.object));
    }
    encoder_.forward_pixels(ws.pixels, ws.features, ws.encoder);
    const Eigen::Index fw = ws.features.cols(), gw = geometry_width(), tw = state_text_.front().cols();
    ws.input.resize(rows, fw + gw + tw);
    for (std::size_t s = 0; s < samples.size(); ++s) {
      const auto& x = samples[s];
      const auto& text = state_text_[std::size_t(x.object)];
      const float w = float(x.frame.width), h = float(x.frame.height);
      for (Eigen::Index k = 0; k < text.rows(); ++k) {
        auto row = ws.input.row(ws.first[s] + k);
        row.head(fw) = ws.features.row(Eigen::Index(s));
        if (gw) row.segment(fw, 4) << T(x.box.x0 / w - 0.5f), T(x.box.y0 / h - 0.5f), T(x.box.x1 / w - 0.5f), T(x.box.y1 / h - 0.5f);
        row.tail(tw) = text.row(k);
      }
    }
    relevance_.forward(ws.input, ws.logits, ws.relevance);
  }

  // argmax over the object's candidate states of sample s (after forward).
  StateId predict(std::span<const StateSample> samples, std::size_t s, const workspace_type& ws) const {
    Eigen::Index best = 0;
    ws.logits.col(0).segment(ws.first[s], Eigen::Index(state_count(samples[s].object))).maxCoeff(&best);
    return StateId(best);
  }

  // How sure the prediction of sample s is: its best state's relevance logit minus the runner-up's
  // (infinite for an object with a single state).
  T margin(std::span<const StateSample> samples, std::size_t s, const workspace_type& ws) const {
    const Eigen::Index n = Eigen::Index(state_count(samples[s].object));
    if (n < 2) return std::numeric_limits<T>::infinity();
    T best = -std::numeric_limits<T>::infinity(), second = best;
    for (Eigen::Index k = 0; k < n; ++k) {
      const T z = ws.logits(ws.first[s] + k, 0);
      if (z > best) second = best, best = z;
      else if (z > second) second = z;
    }
    return best - second;
  }

  // Mean binary cross-entropy over every (crop, candidate state) pair (target 1 for the true state) and
  // its gradient into every parameter (accumulated).
  T bce_backward(std::span<const StateSample> samples, workspace_type& ws) {
    ws.d_logits.setZero(ws.logits.rows(), 1);
    T loss = 0;
    const T scale = T(1) / T(ws.logits.rows());
    for (std::size_t s = 0; s < samples.size(); ++s)
      for (std::size_t k = 0; k < state_count(samples[s].object); ++k) {
        const Eigen::Index r = ws.first[s] + Eigen::Index(k);
        const T z = ws.logits(r, 0), y = StateId(k) == samples[s].state ? T(1) : T(0);
        loss += (std::max(z, T(0)) - z * y + std::log1p(std::exp(-std::abs(z)))) * scale;
        ws.d_logits(r, 0) = (T(1) / (T(1) + std::exp(-z)) - y) * scale;
      }
    relevance_.backward(ws.input, ws.relevance, ws.d_logits, &ws.d_input);
    const Eigen::Index fw = ws.features.cols();
    ws.d_features.setZero(ws.features.rows(), fw);
    for (std::size_t s = 0; s < samples.size(); ++s)
      for (std::size_t k = 0; k < state_count(samples[s].object); ++k)
        ws.d_features.row(Eigen::Index(s)) += ws.d_input.row(ws.first[s] + Eigen::Index(k)).head(fw);
    encoder_.backward_pixels(ws.pixels, ws.encoder, ws.d_features);
    return loss;
  }

  // Names: "crop_encoder.*", "relevance.*".
  void collect(nn::Parameters<T>& out) {
    encoder_.collect(out, "crop_encoder.");
    relevance_.collect(out, "relevance.");
  }

 private:
  int geometry_width() const { return config_.box_features ? 4 : 0; }

  StateClassifierConfig config_;
  PixelEncoder<T> encoder_;
  nn::Mlp<T> relevance_;
  std::vector<nn::Mat<T>> state_text_;  // per object: one row per state description
};

// Every labelled crop of the videos: each frame's objects with a box and a known state.
inline std::vector<StateSample> state_samples(std::span<const TrainingVideo> videos, std::size_t frame_stride = 1) {
  std::vector<StateSample> out;
  for (const auto& v : videos)
    for (std::size_t f = 0; f < v.frames.size() && f < v.states.size() && f < v.boxes.size(); f += frame_stride)
      for (std::size_t c = 0; c < v.states[f].size(); ++c)
        if (v.states[f].known(c) && v.boxes[f].found(c))
          out.push_back({v.frames[f], v.boxes[f].box[c], ObjectId(c), v.states[f][c]});
  return out;
}

struct StateTrainConfig {
  long steps = 1500;
  int batch = 64;
  nn::Adam adam{.lr = 1e-3};
  std::uint64_t seed = 0;
};

// Adam on the BCE loss over random batches of samples; seeded per step like the MPE trainer.
template <class T>
void train_state_classifier(StateClassifier<T>& model, std::span<const StateSample> samples, const StateTrainConfig& cfg,
                            nn::ProgressBar bar = nn::ProgressBar(0)) {
  if (samples.empty()) throw shape_error("train_state_classifier: no labelled crops (videos need states and boxes)");
  nn::Parameters<T> params;
  model.collect(params);
  auto opt = cfg.adam.make_state(params);
  typename StateClassifier<T>::workspace_type ws;
  std::vector<StateSample> batch(std::size_t(cfg.batch));
  for (long step = 0; step < cfg.steps; ++step) {
    nn::Rng rng(cfg.seed * 0x9E3779B97F4A7C15ull + std::uint64_t(step) + 1);
    for (auto& s : batch) s = samples[rng.index(samples.size())];
    model.forward(batch, ws);
    nn::zero_grad(params);
    const T loss = model.bce_backward(batch, ws);
    cfg.adam.update(params, opt);
    bar.update(step + 1, {{"bce", double(loss)}});
  }
}

}  // namespace victor
