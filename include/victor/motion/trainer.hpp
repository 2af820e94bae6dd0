// Trains the Motion Progress Evaluator (§4.3, eq. L_total, Adam): each step samples B motion videos and N
// arbitrary-movement videos, one frame triplet i < j < k from each (with a motion context, also each frame's
// context frame), and takes one Adam step on every trainable parameter. Seeded per step, so the same seed gives the same weights and a resumed run continues
// exactly where it stopped.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "victor/error.hpp"
#include "victor/io/safetensors.hpp"
#include "victor/knowledge/schema.hpp"
#include "victor/motion/losses.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/motion/training_video.hpp"
#include "victor/nn/adam.hpp"
#include "victor/nn/checkpoint.hpp"
#include "victor/nn/progress_bar.hpp"
#include "victor/nn/random.hpp"
#include "victor/similarity/negative_l2.hpp"

namespace victor {

struct MpeTrainConfig {
  long steps = 2000;
  int motion_videos = 32;    // B
  int arbitrary_videos = 8;  // N
  nn::Adam adam{.lr = 1e-3};
  MpeLossWeights weights;
  std::uint64_t seed = 0;
  // l^{≠b} of a motion video is another motion's description (§4.3); with this probability it is drawn among
  // the motion's rivals (the other candidates of the stages it appears in, which it competes with at
  // inference), otherwise uniformly. Needs MpeTrainer's `rivals`; without them every draw is uniform.
  double rival_negatives = 0.5;
  // Beyond the paper: with this probability l^{≠b} is instead one of the motions next to b in a stage's order
  // (MpeTrainer's `neighbours`), whose frames meet b's at a shared boundary: a reach's last frames and the lift's
  // first. 0 keeps the draw above.
  double neighbour_negatives = 0;
  // L_anchor's target (MpeLossWeights::anchor): false, the fraction of the video elapsed, t/(n-1); true, how
  // little of the motion remains, 1 - (n-1-t)/H_b, with H_b + 1 the length of motion b's longest training video.
  // A video that starts near its goal then reads near 1 from its first frame, as its frames would in a longer video.
  bool anchor_to_go = false;
  // Cosine decay of Adam's learning rate from adam.lr at step 0 to adam.lr * final_lr at `steps`; 1 keeps it constant.
  double final_lr = 1;
};

// Per schema motion, the other motions that share a stage with it: the candidates it must be told apart
// from by the motion head (eq. motion*), for MpeTrainer's l^{≠b}.
inline std::vector<std::vector<MotionId>> stage_rivals(const Schema& schema) {
  std::vector<std::vector<MotionId>> out(schema.motions.size());
  for (const auto& st : schema.stages)
    for (MotionId a : st.motions)
      for (MotionId b : st.motions)
        if (a != b && std::find(out[std::size_t(a)].begin(), out[std::size_t(a)].end(), b) == out[std::size_t(a)].end())
          out[std::size_t(a)].push_back(b);
  return out;
}

// Per schema motion, the motions just before and after it in some stage's order (§4.1): those whose videos
// start where its own end, or end where its own start, for MpeTrainConfig::neighbour_negatives.
inline std::vector<std::vector<MotionId>> stage_neighbours(const Schema& schema) {
  std::vector<std::vector<MotionId>> out(schema.motions.size());
  auto add = [&](MotionId a, MotionId b) {
    auto& near = out[std::size_t(a)];
    if (a != b && std::find(near.begin(), near.end(), b) == near.end()) near.push_back(b);
  };
  for (const auto& st : schema.stages)
    for (std::size_t i = 0; i + 1 < st.motions.size(); ++i) {
      add(st.motions[i], st.motions[i + 1]);
      add(st.motions[i + 1], st.motions[i]);
    }
  return out;
}

// Three distinct sorted frame indices of a video of n >= 3 frames.
inline std::array<std::size_t, 3> sample_triplet(std::size_t n, nn::Rng& rng) {
  std::size_t a = rng.index(n), b = rng.index(n - 1), c = rng.index(n - 2);
  if (b >= a) ++b;
  std::array<std::size_t, 3> t{a, b, 0};
  std::sort(t.begin(), t.begin() + 2);
  for (std::size_t x : {t[0], t[1]})
    if (c >= x) ++c;
  t[2] = c;
  std::sort(t.begin(), t.end());
  return t;
}

template <class Model, class S = NegativeL2>
class MpeTrainer {
 public:
  using T = typename Model::scalar_type;

  // text: motion_text_table(...) (one row per schema motion, l^n last).
  // rivals: per motion, the motions its negatives favour (stage_rivals(schema)); may be empty.
  // neighbours: per motion, those of config.neighbour_negatives (stage_neighbours(schema)); may be empty.
  MpeTrainer(Model& model, const Matrix& text, MpeTrainConfig config, std::vector<std::vector<MotionId>> rivals = {},
             std::vector<std::vector<MotionId>> neighbours = {}, S sim = {})
      : model_(&model), text_(text.template cast<T>()), config_(std::move(config)), sim_(std::move(sim)),
        rivals_(std::move(rivals)), neighbours_(std::move(neighbours)) {
    if (text_.rows() < 3) throw shape_error("MpeTrainer: the text table needs at least two motions and l^n");
    if (std::size_t(text_.cols()) != model.text_dim())
      throw shape_error("MpeTrainer: text embeddings have width " + std::to_string(text_.cols()) + ", the heads " +
                        std::to_string(model.text_dim()));
    check_motion_lists(rivals_, "rival");
    check_motion_lists(neighbours_, "neighbour");
    check_config();
    model.collect(params_);
    opt_ = config_.adam.make_state(params_);
  }

  long step_count() const { return long(opt_.step); }
  const MpeTrainConfig& config() const { return config_; }
  const nn::Parameters<T>& parameters() const { return params_; }

  // One Adam step on a sampled batch; returns the batch's losses.
  MpeLosses<T> step(std::span<const TrainingVideo> motion, std::span<const TrainingVideo> arbitrary) {
    nn::Rng rng(config_.seed * 0x9E3779B97F4A7C15ull + std::uint64_t(opt_.step) + 1);
    frames_.clear();
    context_.clear();
    labels_.clear();
    const std::size_t lag = model_->context_lag();
    const int motions = int(text_.rows()) - 1, none = motions;
    if (config_.anchor_to_go) {
      longest_.assign(std::size_t(motions), 0);
      for (const auto& v : motion)
        if (v.motion >= 0 && v.motion < motions)
          longest_[std::size_t(v.motion)] = std::max(longest_[std::size_t(v.motion)], v.frames.size());
    }
    auto add = [&](const TrainingVideo& v, bool is_motion) {
      if (v.frames.size() < 3) throw shape_error("MpeTrainer: a video needs at least 3 frames, got " +
                                                 std::to_string(v.frames.size()));
      if (is_motion && (v.motion < 0 || v.motion >= motions))
        throw shape_error("MpeTrainer: motion " + std::to_string(v.motion) + " is not in the text table");
      TripletLabel label;
      const auto triplet = sample_triplet(v.frames.size(), rng);
      for (std::size_t x = 0; x < 3; ++x) {
        const std::size_t f = triplet[x];
        frames_.push_back(v.frames[f]);
        if (lag) context_.push_back(v.frames[context_index(f, lag)]);
        label.done[x] = config_.anchor_to_go && is_motion
                            ? 1.0f - float(v.frames.size() - 1 - f) / float(longest_[std::size_t(v.motion)] - 1)
                            : float(f) / float(v.frames.size() - 1);
      }
      int negative = int(rng.index(std::uint64_t(is_motion ? motions - 1 : motions)));
      if (is_motion && negative >= v.motion) ++negative;  // another motion's description, l^{≠b}
      if (is_motion && !rivals_.empty() && !rivals_[std::size_t(v.motion)].empty() &&
          rng.uniform() < config_.rival_negatives) {
        const auto& near = rivals_[std::size_t(v.motion)];
        negative = near[rng.index(near.size())];
      }
      if (is_motion && config_.neighbour_negatives > 0 && !neighbours_.empty() &&
          !neighbours_[std::size_t(v.motion)].empty() && rng.uniform() < config_.neighbour_negatives) {
        const auto& near = neighbours_[std::size_t(v.motion)];
        negative = near[rng.index(near.size())];
      }
      if (!is_motion && v.mimics != arbitrary_motion) {  // drawn above all the same, so the stream stays the paper's
        if (v.mimics < 0 || v.mimics >= motions)
          throw shape_error("MpeTrainer: an arbitrary-movement video mimics motion " + std::to_string(v.mimics) +
                            ", not a row of the text table (0.." + std::to_string(motions - 1) + ")");
        negative = v.mimics;
      }
      label.positive = is_motion ? v.motion : none;
      label.negative = negative;
      label.motion_video = is_motion;
      labels_.push_back(label);
    };
    if (motion.empty()) throw shape_error("MpeTrainer: no motion videos to train on");
    for (int b = 0; b < config_.motion_videos; ++b) add(motion[rng.index(motion.size())], true);
    if (!arbitrary.empty())
      for (int b = 0; b < config_.arbitrary_videos; ++b) add(arbitrary[rng.index(arbitrary.size())], false);

    model_->forward(frames_, context_, F_, M_, P_, tape_);
    const auto losses = mpe_losses(sim_, F_, M_, P_, text_, labels_, config_.weights, dF_, dM_, dP_);
    nn::zero_grad(params_);
    model_->backward(F_, tape_, dF_, dM_, dP_);
    nn::Adam adam = config_.adam;
    const double done = config_.steps > 0 ? std::min(1.0, double(opt_.step) / double(config_.steps)) : 1.0;
    adam.lr *= config_.final_lr + (1 - config_.final_lr) * 0.5 * (1 + std::cos(std::numbers::pi * done));
    adam.update(params_, opt_);
    return losses;
  }

  // Steps until config.steps are done (continuing a resumed run), drawing a progress bar.
  void train(std::span<const TrainingVideo> motion, std::span<const TrainingVideo> arbitrary,
             nn::ProgressBar bar = nn::ProgressBar(0)) {
    bar.resume_from(step_count());
    while (step_count() < config_.steps) {
      const auto l = step(motion, arbitrary);
      std::vector<std::pair<std::string, double>> shown{{"tcn", double(l.tcn)}, {"mcn", double(l.mcn)}, {"lfcn", double(l.lfcn)}};
      if (config_.weights.anchor != 0) shown.emplace_back("anchor", double(l.anchor));
      if (config_.weights.progress_contrast != 0) shown.emplace_back("pcn", double(l.pcn));
      bar.update(step_count(), shown);
    }
  }

  // Optimiser state for resuming: Adam moments and step under "<prefix>adam.".
  void save_state(safetensors::Writer& w, const std::string& prefix) const
    requires std::is_same_v<T, float>
  {
    nn::write_adam_state(w, params_, opt_, prefix + "adam.");
  }
  void load_state(const safetensors::File& f, const std::string& prefix)
    requires std::is_same_v<T, float>
  {
    opt_ = nn::read_adam_state(f, params_, prefix + "adam.");
  }

 private:
  // Refuses, before a long run starts on it, a config that would sample no motion video, or whose draw
  // probabilities or final learning-rate fraction lie outside [0, 1].
  void check_config() const {
    const auto refuse = [](const std::string& what, const std::string& value, const std::string& expected) {
      throw shape_error("MpeTrainer: " + what + " is " + value + ", expected " + expected);
    };
    if (config_.steps < 0) refuse("steps", std::to_string(config_.steps), "0 or more");
    if (config_.motion_videos < 1) refuse("motion_videos (B)", std::to_string(config_.motion_videos), "at least 1");
    if (config_.arbitrary_videos < 0)
      refuse("arbitrary_videos (N)", std::to_string(config_.arbitrary_videos), "0 or more");
    for (const auto& [what, p] : {std::pair<std::string, double>{"rival_negatives", config_.rival_negatives},
                                  {"neighbour_negatives", config_.neighbour_negatives},
                                  {"final_lr", config_.final_lr}})
      if (!(p >= 0 && p <= 1)) refuse(what, std::to_string(p), "a value in [0, 1]");
  }

  // A list per motion of other motions of the text table (rivals or neighbours), or none.
  void check_motion_lists(const std::vector<std::vector<MotionId>>& lists, const std::string& what) const {
    if (!lists.empty() && lists.size() + 1 != std::size_t(text_.rows()))
      throw shape_error("MpeTrainer: " + what + "s of " + std::to_string(lists.size()) + " motions for " +
                        std::to_string(text_.rows() - 1) + " motions");
    for (std::size_t a = 0; a < lists.size(); ++a)
      for (MotionId b : lists[a])
        if (b < 0 || b + 1 >= text_.rows() || std::size_t(b) == a)
          throw shape_error("MpeTrainer: motion " + std::to_string(a) + " has " + what + " " + std::to_string(b) +
                            ", expected another motion of the text table");
  }

  Model* model_;
  nn::Mat<T> text_;
  MpeTrainConfig config_;
  S sim_;
  std::vector<std::vector<MotionId>> rivals_;      // per motion: the motions its negatives favour
  std::vector<std::vector<MotionId>> neighbours_;  // per motion: its stage neighbours (neighbour_negatives)
  nn::Parameters<T> params_;
  nn::AdamState<T> opt_;
  // Batch scratch, reused every step.
  std::vector<ImageView> frames_, context_;
  std::vector<TripletLabel> labels_;
  std::vector<std::size_t> longest_;  // per motion, its longest video's length (anchor_to_go)
  nn::Mat<T> F_, M_, P_, dF_, dM_, dP_;
  typename Model::tape_type tape_;
};

}  // namespace victor
