// The LOReL baseline (Nair et al. 2022), trained here on full-length task videos: a classifier
// f(o_0, o_t, l) = MLP[phi(o_0), phi(o_t), e(l)] with binary cross-entropy, whose positives are an
// episode's start with a late frame (the last `alpha` of the video) and its instruction, and whose
// negatives are the same pair reversed and the pair with another task's instruction. The potential
// is sigmoid(f(o_0, o_t, l)), shaped as in §4.4.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "shaping.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/nn.hpp"
#include "victor_models.hpp"
#include "videos.hpp"

namespace victor::rl {

struct LorelSettings {
  PixelEncoderConfig encoder{.input = 32, .hidden = {256}, .dim = 64};
  std::vector<int> hidden{128};
  HashTextEncoder text{};
  long steps = 1500;
  int batch = 32;
  double alpha = 0.25;  // Table 13
  nn::Adam adam{.lr = 1e-3};
  std::uint64_t seed = 0;
};

class LorelModel {
 public:
  LorelModel(const LorelSettings& s, nn::Rng& rng) : encoder_(s.encoder, rng), classifier_(widths(s), nn::Activation::relu, rng) {}

  // Logits f(o_0, o_t, l) of rows already assembled as [phi(o_0), phi(o_t), e(l)].
  void logits(const Matrix& rows, Matrix& out, nn::MlpTape<float>& tape) const { classifier_.forward(rows, out, tape); }
  void embed(std::span<const ImageView> frames, Matrix& f) const { encoder_.encode(frames, f); }
  std::size_t dim() const { return encoder_.dim(); }

  PixelEncoder<float>& encoder() { return encoder_; }
  nn::Mlp<float>& classifier() { return classifier_; }

 private:
  static std::vector<int> widths(const LorelSettings& s) {
    std::vector<int> w{2 * s.encoder.dim + int(s.text.dim())};
    w.insert(w.end(), s.hidden.begin(), s.hidden.end());
    w.push_back(1);
    return w;
  }
  PixelEncoder<float> encoder_;
  nn::Mlp<float> classifier_;
};

inline LorelModel train_lorel(const LorelSettings& s, const VideoSet& tasks) {
  nn::Rng rng(s.seed * 131 + 7);
  LorelModel model(s, rng);
  nn::Parameters<float> params;
  model.encoder().collect(params, "encoder.");
  model.classifier().collect(params, "classifier.");
  auto opt = s.adam.make_state(params);
  const Matrix text = task_text_table(s.text).topRows(tw::task_count);  // e(l) of every instruction
  const Eigen::Index d = Eigen::Index(model.dim()), td = text.cols(), b = s.batch;
  std::vector<ImageView> frames;
  PixelEncoder<float>::tape_type tape;
  nn::MlpTape<float> ctape;
  nn::Mat<float> f, df, rows(3 * b, 2 * d + td), logits, dlogits(3 * b, 1), drows;
  for (long step = 0; step < s.steps; ++step) {
    frames.assign(std::size_t(2 * b), ImageView{});
    for (Eigen::Index i = 0; i < b; ++i) {
      const TrainingVideo& v = tasks.videos[rng.index(tasks.videos.size())];
      const std::size_t n = v.frames.size();
      const auto late = std::size_t(std::floor(double(n - 1) * (1 - s.alpha)));
      const std::size_t t = late + rng.index(n - late);
      frames[std::size_t(i)] = v.frames[0];
      frames[std::size_t(b + i)] = v.frames[t];
      int other = int(rng.index(tw::task_count - 1));
      if (other >= v.motion) ++other;
      rows.block(3 * i, 2 * d, 3, td) << text.row(v.motion), text.row(v.motion), text.row(other);
    }
    model.encoder().forward(frames, f, tape);
    for (Eigen::Index i = 0; i < b; ++i) {
      rows.block(3 * i, 0, 1, 2 * d) << f.row(i), f.row(b + i);      // positive
      rows.block(3 * i + 1, 0, 1, 2 * d) << f.row(b + i), f.row(i);  // reversed
      rows.block(3 * i + 2, 0, 1, 2 * d) << f.row(i), f.row(b + i);  // mismatched instruction
    }
    model.logits(rows, logits, ctape);
    // BCE with logits: dL/dz = sigmoid(z) - y, averaged.
    for (Eigen::Index r = 0; r < 3 * b; ++r)
      dlogits(r, 0) = (1.f / (1.f + std::exp(-logits(r, 0))) - (r % 3 == 0 ? 1.f : 0.f)) / float(3 * b);
    nn::zero_grad(params);
    model.classifier().backward(rows, ctape, dlogits, &drows);
    df = nn::Mat<float>::Zero(f.rows(), f.cols());
    for (Eigen::Index i = 0; i < b; ++i) {
      df.row(i) += drows.block(3 * i, 0, 1, d) + drows.block(3 * i + 1, d, 1, d) + drows.block(3 * i + 2, 0, 1, d);
      df.row(b + i) += drows.block(3 * i, d, 1, d) + drows.block(3 * i + 1, 0, 1, d) + drows.block(3 * i + 2, d, 1, d);
    }
    model.encoder().backward(tape, df);
    s.adam.update(params, opt);
  }
  return model;
}

// phi(o_t) = sigmoid f(o_0, o_t, l) for one task; o_0 is each environment's first frame.
class LorelReward final : public ShapedPotential {
 public:
  LorelReward(LorelModel model, const HashTextEncoder& text, int task) : model_(std::move(model)) {
    text.encode(std::vector<std::string>{std::string(tw::task_names[std::size_t(task)])}, instruction_);
  }
  void begin(std::size_t n) override {
    ShapedPotential::begin(n);
    first_.resize(Eigen::Index(n), Eigen::Index(model_.dim()));
  }

 protected:
  void start_episode(std::size_t i, const Observation& first) override {
    model_.embed(std::span<const ImageView>(&first.frame, 1), f_);
    first_.row(Eigen::Index(i)) = f_.row(0);
  }
  void raw_potentials(std::span<const Observation> obs, std::span<float> out, std::size_t first_env) override {
    frames_.clear();
    for (const auto& o : obs) frames_.push_back(o.frame);
    model_.embed(frames_, f_);
    const auto d = Eigen::Index(model_.dim()), n = Eigen::Index(obs.size());
    rows_.resize(n, 2 * d + instruction_.cols());
    for (Eigen::Index i = 0; i < n; ++i)
      rows_.row(i) << first_.row(Eigen::Index(first_env) + i), f_.row(i), instruction_.row(0);
    model_.logits(rows_, logits_, tape_);
    for (Eigen::Index i = 0; i < n; ++i) out[std::size_t(i)] = 1.f / (1.f + std::exp(-logits_(i, 0)));
  }

 private:
  LorelModel model_;
  Matrix instruction_, first_, f_, rows_, logits_;
  std::vector<ImageView> frames_;
  nn::MlpTape<float> tape_;
};

}  // namespace victor::rl
