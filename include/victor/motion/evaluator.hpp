// The learned Motion Progress Evaluator at inference (§4.3 "Inference"): motion* = argmax over the detected
// stage's candidates of S(m, l^mo); confidence of motion* against l^n through a ConfidenceRule; the first
// motion with progress 0 when confidence <= lambda_c; otherwise progress from S(p, l^motion). A MotionEvaluator.
#pragma once

#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/concepts.hpp"
#include "victor/motion/confidence.hpp"
#include "victor/motion/progress.hpp"
#include "victor/motion/text_table.hpp"
#include "victor/nn/parameter.hpp"
#include "victor/similarity/negative_l2.hpp"

namespace victor {

template <class Model, TextEncoder Text, SimilarityFunction S = NegativeL2, ConfidenceRule Confidence = WellPosedConfidence,
          class Progress = WellPosedProgress>
class MotionProgressEvaluator {
 public:
  using T = typename Model::scalar_type;

  // Per task: the text embedding of every candidate motion of every stage, and l^n.
  struct task_type {
    std::vector<nn::Mat<T>> stage_motions;
    nn::Mat<T> arbitrary;  // 1 x dim
  };
  struct workspace_type {
    std::vector<ImageView> frames;
    nn::Mat<T> f, m, p;
    typename Model::tape_type tape;
  };

  MotionProgressEvaluator() = default;
  MotionProgressEvaluator(Model model, Text text, S sim = {}, Confidence confidence = {}, Progress progress = {},
                          float lambda_c = 0.2f)
      : model_(std::move(model)), text_(std::move(text)), sim_(std::move(sim)), confidence_(std::move(confidence)),
        progress_(std::move(progress)), lambda_c_(lambda_c) {}

  const Model& model() const { return model_; }
  const Text& text_encoder() const { return text_; }
  float lambda_c() const { return lambda_c_; }

  task_type prepare(const TaskKnowledge& k) const {
    if (!k.schema) throw schema_error("MotionProgressEvaluator::prepare: the task knowledge has no schema");
    task_type t;
    for (const auto& st : k.stages) {
      std::vector<std::string> texts;
      for (MotionId mo : st.motions) texts.push_back(k.schema->motions.at(std::size_t(mo)));
      t.stage_motions.push_back(embed(texts));
    }
    t.arbitrary = embed({arbitrary_movement_text});
    return t;
  }

  workspace_type make_workspace(const task_type&, std::size_t n) const {
    workspace_type ws;
    ws.frames.reserve(n);
    return ws;
  }

  void evaluate(const task_type& t, std::span<const Observation> obs, std::span<const StageIndex> stages,
                std::span<MotionEstimate> out, workspace_type& ws) const {
    ws.frames.clear();
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (obs[i].frame.empty()) throw shape_error("MotionProgressEvaluator: observation " + std::to_string(i) + " has no frame");
      ws.frames.push_back(obs[i].frame);
    }
    model_.forward(ws.frames, ws.f, ws.m, ws.p, ws.tape);
    for (std::size_t i = 0; i < obs.size(); ++i) out[i] = estimate(t, stages[i], Eigen::Index(i), ws);
  }

  // The estimate for row `r` of the workspace's embeddings at stage `stage` (the goal stage has no motions).
  MotionEstimate estimate(const task_type& t, StageIndex stage, Eigen::Index r, const workspace_type& ws) const {
    if (stage < 0 || std::size_t(stage) >= t.stage_motions.size()) return {0, 0.0f, 1.0f};
    const auto& candidates = t.stage_motions[std::size_t(stage)];
    int best = 0;
    T s_star = -std::numeric_limits<T>::infinity();
    for (Eigen::Index c = 0; c < candidates.rows(); ++c) {
      const T s = sim_(ws.m.row(r), candidates.row(c));
      if (s > s_star) s_star = s, best = int(c);
    }
    const float confidence = float(confidence_(float(s_star), float(sim_(ws.m.row(r), t.arbitrary.row(0)))));
    if (!(confidence > lambda_c_)) return {0, 0.0f, confidence};
    return {best, float(progress_(float(sim_(ws.p.row(r), candidates.row(best))))), confidence};
  }

 private:
  nn::Mat<T> embed(const std::vector<std::string>& texts) const {
    Matrix e;
    text_.encode(texts, e);
    if (std::size_t(e.cols()) != model_.text_dim())
      throw shape_error("MotionProgressEvaluator: the text encoder gives width " + std::to_string(e.cols()) +
                        ", the heads were trained for " + std::to_string(model_.text_dim()));
    return e.template cast<T>();
  }

  Model model_;
  Text text_;
  S sim_;
  Confidence confidence_;
  Progress progress_;
  float lambda_c_ = 0.2f;
};

}  // namespace victor
