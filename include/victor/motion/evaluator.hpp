// The learned Motion Progress Evaluator at inference (§4.3 "Inference"): motion* among the detected stage's
// candidates from S(m, l^mo) through a Selection rule (the paper's argmax, or a filter over the environment's
// frames); confidence of motion* against l^n through a ConfidenceRule; the first motion with progress 0 when
// confidence <= lambda_c; otherwise progress from S(p, l^motion) (and motion*'s MotionId, for a rule that reads
// it: MotionAwareProgress); a Selection with a progressed() hook is told S(p, l^motion) of each frame's motion*
// (FilteredSelection::advance_bar). A MotionEvaluator. A model with a motion context (MpeHeadConfig::context_lag)
// gets each environment's base embeddings of its recent frames.
#pragma once

#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/concepts.hpp"
#include "victor/motion/confidence.hpp"
#include "victor/motion/progress.hpp"
#include "victor/motion/selection.hpp"
#include "victor/motion/text_table.hpp"
#include "victor/nn/parameter.hpp"
#include "victor/similarity/negative_l2.hpp"

namespace victor {

// A model whose heads may also see the base embeddings of earlier frames (MotionProgressModel).
template <class M>
concept ContextModel = requires(const M& m) {
  { m.context_lag() } -> std::convertible_to<std::size_t>;
};

template <class Model, TextEncoder Text, SimilarityFunction S = NegativeL2, ConfidenceRule Confidence = WellPosedConfidence,
          class Progress = WellPosedProgress, class Selection = PerFrameSelection>
class MotionProgressEvaluator {
 public:
  using T = typename Model::scalar_type;

  // Per task: the text embedding of every candidate motion of every stage, and l^n.
  struct task_type {
    std::vector<nn::Mat<T>> stage_motions;
    std::vector<std::vector<MotionId>> stage_motion_ids;  // the schema's MotionId of each of those rows
    nn::Mat<T> arbitrary;  // 1 x dim
  };
  struct workspace_type {
    std::vector<ImageView> frames;
    nn::Mat<T> f, m, p;
    typename Model::tape_type tape;
    std::vector<float> similarity;  // S(m, l^mo_c) of one frame's candidates
    // Per environment of the batch (observation i of every call is environment i), what Selection remembers.
    std::vector<typename Selection::state_type> memory;
    // With a motion context: per environment the base embeddings of its last context_lag frames (frame t in
    // row t mod lag) and how many frames it has shown; and the context rows of the batch.
    std::vector<nn::Mat<T>> recent;
    std::vector<std::size_t> shown;
    nn::Mat<T> context;
  };

  MotionProgressEvaluator() = default;
  MotionProgressEvaluator(Model model, Text text, S sim = {}, Confidence confidence = {}, Progress progress = {},
                          float lambda_c = 0.2f, Selection selection = {})
      : model_(std::move(model)), text_(std::move(text)), sim_(std::move(sim)), confidence_(std::move(confidence)),
        progress_(std::move(progress)), selection_(std::move(selection)), lambda_c_(lambda_c) {}

  const Model& model() const { return model_; }
  const Text& text_encoder() const { return text_; }
  float lambda_c() const { return lambda_c_; }
  const Selection& selection() const { return selection_; }
  const Progress& progress() const { return progress_; }

  task_type prepare(const TaskKnowledge& k) const {
    if (!k.schema) throw schema_error("MotionProgressEvaluator::prepare: the task knowledge has no schema");
    task_type t;
    for (const auto& st : k.stages) {
      std::vector<std::string> texts;
      for (MotionId mo : st.motions) texts.push_back(k.schema->motions.at(std::size_t(mo)));
      t.stage_motions.push_back(embed(texts));
      t.stage_motion_ids.push_back(st.motions);
    }
    t.arbitrary = embed({arbitrary_movement_text});
    return t;
  }

  workspace_type make_workspace(const task_type&, std::size_t n) const {
    workspace_type ws;
    ws.frames.reserve(n);
    ws.memory.assign(n, {});
    ws.shown.assign(n, 0);
    return ws;
  }

  // Forgets what environment i of the batch has shown, for its next episode.
  void reset(workspace_type& ws, std::size_t i) const {
    if (i < ws.memory.size()) ws.memory[i] = {};
    if (i < ws.shown.size()) ws.shown[i] = 0;
  }

  void evaluate(const task_type& t, std::span<const Observation> obs, std::span<const StageIndex> stages,
                std::span<MotionEstimate> out, workspace_type& ws) const {
    ws.frames.clear();
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (obs[i].frame.empty()) throw shape_error("MotionProgressEvaluator: observation " + std::to_string(i) + " has no frame");
      ws.frames.push_back(obs[i].frame);
    }
    if (ws.memory.size() != obs.size()) {  // another batch: no memory
      ws.memory.assign(obs.size(), {});
      ws.shown.assign(obs.size(), 0);
    }
    forward(ws);
    for (std::size_t i = 0; i < obs.size(); ++i) out[i] = estimate(t, stages[i], i, ws);
  }

 private:
  // f, m and p of the workspace's frames.
  void forward(workspace_type& ws) const {
    if constexpr (ContextModel<Model>) {
      if (model_.context_lag()) {
        model_.embed(ws.frames, ws.f, ws.tape);
        recall_context(ws);
        model_.heads(ws.f, ws.context, ws.m, ws.p, ws.tape);
        return;
      }
    }
    model_.forward(ws.frames, ws.f, ws.m, ws.p, ws.tape);
  }

  // The context row of every environment: the base embedding of its frame context_lag() steps back, of its
  // first frame while it has shown fewer, and of the frame itself at its first; then remembers this frame.
  // This is the context the trainer gives a video's frames.
  void recall_context(workspace_type& ws) const
    requires ContextModel<Model>
  {
    const std::size_t lag = model_.context_lag(), n = ws.frames.size();
    ws.recent.resize(n);
    ws.context.resize(ws.f.rows(), ws.f.cols());
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Index r = Eigen::Index(i);
      nn::Mat<T>& recent = ws.recent[i];
      if (recent.rows() != Eigen::Index(lag) || recent.cols() != ws.f.cols()) recent.resize(Eigen::Index(lag), ws.f.cols());
      const std::size_t t = ws.shown[i]++;
      ws.context.row(r) = t == 0 ? ws.f.row(r) : recent.row(Eigen::Index(t >= lag ? t % lag : 0));
      recent.row(Eigen::Index(t % lag)) = ws.f.row(r);
    }
  }

  // The estimate for environment i (row i of the workspace's embeddings) at stage `stage`; the goal stage has
  // no motions.
  MotionEstimate estimate(const task_type& t, StageIndex stage, std::size_t i, workspace_type& ws) const {
    if (stage < 0 || std::size_t(stage) >= t.stage_motions.size()) return {0, 0.0f, 1.0f};
    const auto& candidates = t.stage_motions[std::size_t(stage)];
    const Eigen::Index r = Eigen::Index(i);
    ws.similarity.resize(std::size_t(candidates.rows()));
    for (Eigen::Index c = 0; c < candidates.rows(); ++c) ws.similarity[std::size_t(c)] = float(sim_(ws.m.row(r), candidates.row(c)));
    const int best = selection_(std::span<const float>(ws.similarity), stage, ws.memory[i]);
    const float s_star = ws.similarity[std::size_t(best)];
    const float confidence = float(confidence_(s_star, float(sim_(ws.m.row(r), t.arbitrary.row(0)))));
    const bool confident = confidence > lambda_c_;
    const float s_progress =
        confident ? float(sim_(ws.p.row(r), candidates.row(best))) : -std::numeric_limits<float>::infinity();
    const MotionId motion = t.stage_motion_ids[std::size_t(stage)][std::size_t(best)];
    if constexpr (requires { selection_.progressed(s_progress, motion, ws.memory[i]); })
      selection_.progressed(s_progress, motion, ws.memory[i]);  // a Selection that weighs progress hears it
    if (!confident) return {0, 0.0f, confidence};
    return {best, read_progress(progress_, s_progress, motion), confidence};
  }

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
  Selection selection_;
  float lambda_c_ = 0.2f;
};

}  // namespace victor
