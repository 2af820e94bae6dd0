// The LIV baseline (Ma et al. 2023), trained here on full-length task videos: an image encoder phi
// and a projection psi of the frozen instruction embedding, trained with VIP's value-implicit
// objective towards the goal frame and towards the instruction, plus LIV's InfoNCE alignment of
// goal frames and instructions. V(o; g) = S(phi(o), g) with S = -L2; the reward potential is
// S(phi(o_t), psi(l)), shaped as in §4.4.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "shaping.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/nn.hpp"
#include "victor/similarity/negative_l2.hpp"
#include "victor_models.hpp"
#include "videos.hpp"

namespace victor::rl {

struct LivSettings {
  PixelEncoderConfig encoder{.input = 32, .hidden = {256}, .dim = 64};
  HashTextEncoder text{};
  long steps = 1500;
  int batch = 32;
  double gamma = 0.98;  // VIP's discount
  nn::Adam adam{.lr = 1e-3, .weight_decay = 1e-3};
  std::uint64_t seed = 0;
};

class LivModel {
 public:
  LivModel(const LivSettings& s, nn::Rng& rng)
      : encoder_(s.encoder, rng), projection_(int(s.text.dim()), s.encoder.dim, rng) {}

  // psi(l) of one instruction.
  RowVector instruction(const HashTextEncoder& text, const std::string& l) const {
    Matrix e, z;
    text.encode(std::vector<std::string>{l}, e);
    projection_.forward(e, z);
    return z.row(0);
  }
  // S(phi(o), z) of every frame.
  void similarities(std::span<const ImageView> frames, const RowVector& z, std::span<float> out) const {
    thread_local Matrix f;
    encoder_.encode(frames, f);
    for (Eigen::Index i = 0; i < f.rows(); ++i) out[std::size_t(i)] = NegativeL2{}(f.row(i), z);
  }

  PixelEncoder<float>& encoder() { return encoder_; }
  nn::Linear<float>& projection() { return projection_; }

 private:
  PixelEncoder<float> encoder_;
  nn::Linear<float> projection_;
};

// One VIP term for goals G (rows): (1-gamma)·mean(-V(o_0; G)) + log mean exp(V(o_t; G) + 1 - gamma·V(o_t+1; G))
// (reward -1 away from the goal). Accumulates dL/d(frame embeddings) and dL/dG.
inline float vip_loss(const Matrix& f0, const Matrix& ft, const Matrix& ft1, const Matrix& goal, double gamma,
                      Matrix& d0, Matrix& dt, Matrix& dt1, Matrix& dgoal) {
  const NegativeL2 s;
  const Eigen::Index b = f0.rows();
  const float g = float(gamma), inv = 1.f / float(b);
  Eigen::VectorXf x(b);
  float first = 0;
  for (Eigen::Index i = 0; i < b; ++i) {
    first -= s(f0.row(i), goal.row(i));
    x(i) = s(ft.row(i), goal.row(i)) + 1.f - g * s(ft1.row(i), goal.row(i));
  }
  const float mx = x.maxCoeff();
  const Eigen::VectorXf w = (x.array() - mx).exp().matrix();
  const float lse = mx + std::log(w.sum() * inv);
  const Eigen::VectorXf soft = w / w.sum();
  RowVector ga, gb;
  for (Eigen::Index i = 0; i < b; ++i) {
    s.gradient(f0.row(i), goal.row(i), ga, gb);  // dL/dV0 = -(1-gamma)/B
    d0.row(i) += -(1 - g) * inv * ga;
    dgoal.row(i) += -(1 - g) * inv * gb;
    s.gradient(ft.row(i), goal.row(i), ga, gb);  // dL/dVt = softmax_i
    dt.row(i) += soft(i) * ga;
    dgoal.row(i) += soft(i) * gb;
    s.gradient(ft1.row(i), goal.row(i), ga, gb);  // dL/dVt+1 = -gamma·softmax_i
    dt1.row(i) += -g * soft(i) * ga;
    dgoal.row(i) += -g * soft(i) * gb;
  }
  return (1 - g) * first * inv + lse;
}

// InfoNCE of goal frames against every instruction: -log softmax_c S(phi(g_i), psi(l_c)) at c = label_i.
inline float alignment_loss(const Matrix& goal, const Matrix& texts, const std::vector<int>& label, Matrix& dgoal,
                            Matrix& dtexts) {
  const NegativeL2 s;
  Matrix logits;
  s.pairwise(goal, texts, logits);
  const float inv = 1.f / float(goal.rows());
  float loss = 0;
  RowVector ga, gb;
  for (Eigen::Index i = 0; i < goal.rows(); ++i) {
    const float mx = logits.row(i).maxCoeff();
    const Eigen::RowVectorXf e = (logits.row(i).array() - mx).exp().matrix();
    const float z = e.sum();
    loss += -(logits(i, label[std::size_t(i)]) - mx - std::log(z)) * inv;
    for (Eigen::Index c = 0; c < texts.rows(); ++c) {
      const float dl = (e(c) / z - (c == label[std::size_t(i)] ? 1.f : 0.f)) * inv;
      s.gradient(goal.row(i), texts.row(c), ga, gb);
      dgoal.row(i) += dl * ga;
      dtexts.row(c) += dl * gb;
    }
  }
  return loss;
}

// Trains on task videos (label = task index): per step, `batch` videos, each giving o_0, o_t, o_t+1 and the goal frame.
inline LivModel train_liv(const LivSettings& s, const VideoSet& tasks) {
  nn::Rng rng(s.seed * 31 + 5);
  LivModel model(s, rng);
  nn::Parameters<float> params;
  model.encoder().collect(params, "encoder.");
  model.projection().collect(params, "projection.");
  auto opt = s.adam.make_state(params);
  const Matrix text = task_text_table(s.text).topRows(tw::task_count);  // e(l) of every instruction
  std::vector<ImageView> frames;
  std::vector<int> label;
  PixelEncoder<float>::tape_type tape;
  nn::Mat<float> f, df, lang, dlang;
  for (long step = 0; step < s.steps; ++step) {
    frames.clear();
    label.clear();
    std::vector<ImageView> f0, ft, ft1, fg;
    for (int b = 0; b < s.batch; ++b) {
      const TrainingVideo& v = tasks.videos[rng.index(tasks.videos.size())];
      const std::size_t n = v.frames.size(), t = rng.index(n - 2);
      f0.push_back(v.frames[0]), ft.push_back(v.frames[t]), ft1.push_back(v.frames[t + 1]), fg.push_back(v.frames[n - 1]);
      label.push_back(v.motion);
    }
    for (auto* part : {&f0, &ft, &ft1, &fg}) frames.insert(frames.end(), part->begin(), part->end());
    model.encoder().forward(frames, f, tape);
    model.projection().forward(text, lang);
    const Eigen::Index b = s.batch;
    Matrix e0 = f.topRows(b), et = f.middleRows(b, b), et1 = f.middleRows(2 * b, b), eg = f.bottomRows(b);
    Matrix d0 = Matrix::Zero(b, f.cols()), dt = d0, dt1 = d0, dg = d0, dl_goal = d0;
    Matrix lang_goal(b, f.cols());
    for (Eigen::Index i = 0; i < b; ++i) lang_goal.row(i) = lang.row(label[std::size_t(i)]);
    dlang = nn::Mat<float>::Zero(lang.rows(), lang.cols());
    vip_loss(e0, et, et1, eg, s.gamma, d0, dt, dt1, dg);             // VIP towards the goal frame
    vip_loss(e0, et, et1, lang_goal, s.gamma, d0, dt, dt1, dl_goal);  // ... and towards the instruction
    for (Eigen::Index i = 0; i < b; ++i) dlang.row(label[std::size_t(i)]) += dl_goal.row(i);
    alignment_loss(eg, lang, label, dg, dlang);
    df.resize(f.rows(), f.cols());
    df << d0, dt, dt1, dg;
    nn::zero_grad(params);
    model.encoder().backward(tape, df);
    model.projection().backward(text, dlang, nullptr);
    s.adam.update(params, opt);
  }
  return model;
}

// phi(o_t) = S(phi(o_t), psi(l)) for one task.
class LivReward final : public ShapedPotential {
 public:
  LivReward(LivModel model, const HashTextEncoder& text, int task)
      : model_(std::move(model)), goal_(model_.instruction(text, std::string(tw::task_names[std::size_t(task)]))) {}

 protected:
  void raw_potentials(std::span<const Observation> obs, std::span<float> out, std::size_t) override {
    frames_.clear();
    for (const auto& o : obs) frames_.push_back(o.frame);
    model_.similarities(frames_, goal_, out);
  }

 private:
  LivModel model_;
  RowVector goal_;
  std::vector<ImageView> frames_;
};

}  // namespace victor::rl
