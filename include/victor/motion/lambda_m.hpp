// The progress range of a trained Motion Progress Evaluator, measured on its motion videos: mean -S(p, l^b)
// at the first frame of motion b's videos, where the motion is not yet begun, and at the last, where it is done.
// choose_lambda_m (§4.4, Appendix D) reads it as the paper does: lambda_m is "the biggest range of the progress
// (embedding distance from language to motion)", so that a later motion's potential starts above an earlier
// one's; WellPosedProgress{lambda_m} then reads about 0 at the start of the longest-range motion, whatever the
// scale of the text embeddings (Table 14's 36 fits its embeddings, not every model's). CalibratedProgress
// (beyond the paper) reads each motion's own range.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "victor/error.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/motion/progress.hpp"
#include "victor/motion/training_video.hpp"
#include "victor/nn/parameter.hpp"
#include "victor/similarity/negative_l2.hpp"
#include "victor/tensor.hpp"

namespace victor {

namespace detail {
// Adds -S(p_i, l^{label_i}) of `frames` (with their motion contexts) to sum[label_i].
template <class Model, class S>
void add_distances(const Model& model, const Matrix& text, const std::vector<ImageView>& frames,
                   const std::vector<ImageView>& context, const std::vector<int>& label, const S& sim,
                   std::vector<double>& sum) {
  using T = typename Model::scalar_type;
  nn::Mat<T> f, m, p;
  typename Model::tape_type tape;
  model.forward(frames, model.context_lag() ? std::span<const ImageView>(context) : std::span<const ImageView>(), f, m,
                p, tape);
  for (std::size_t i = 0; i < frames.size(); ++i)
    sum[std::size_t(label[i])] -= double(sim(p.row(Eigen::Index(i)).template cast<float>(), text.row(label[i])));
}
}  // namespace detail

// `videos`: motion videos labelled with rows of `text` (motion_text_table: one row per motion, l^n last);
// arbitrary-movement videos are skipped. Throws victor::shape_error for a label outside the table, an empty
// video, and when there is no motion video at all.
template <class Model, class S = NegativeL2>
ProgressRange measure_progress_range(const Model& model, const Matrix& text, std::span<const TrainingVideo> videos,
                                     S sim = {}) {
  const int motions = check_motion_labels(text, videos, "measure_progress_range");
  // A first frame's motion context is itself (context_index(0, lag) = 0); a last frame's is the trainer's.
  std::vector<ImageView> first, last, last_context;
  std::vector<int> label;
  for (std::size_t v = 0; v < videos.size(); ++v) {
    const TrainingVideo& video = videos[v];
    if (video.motion == arbitrary_motion) continue;
    const std::size_t n = video.frames.size();
    if (n == 0) throw shape_error("measure_progress_range: video " + std::to_string(v) + " has no frames");
    first.push_back(video.frames.front());
    last.push_back(video.frames.back());
    last_context.push_back(video.frames[context_index(n - 1, model.context_lag())]);
    label.push_back(video.motion);
  }
  if (first.empty()) throw shape_error("measure_progress_range: no motion video to measure the progress range on");
  ProgressRange r{std::vector<double>(std::size_t(motions), 0.0), std::vector<double>(std::size_t(motions), 0.0),
                  std::vector<int>(std::size_t(motions), 0)};
  detail::add_distances(model, text, first, first, label, sim, r.start);
  detail::add_distances(model, text, last, last_context, label, sim, r.end);
  for (int b : label) ++r.videos[std::size_t(b)];
  for (std::size_t b = 0; b < r.videos.size(); ++b) {
    const double n = r.videos[b] ? double(r.videos[b]) : std::nan("");
    r.start[b] /= n;
    r.end[b] /= n;
  }
  return r;
}

// lambda_m: the largest mean start distance over the measured motions. Throws victor::shape_error when it is not
// a finite value > 0 (an untrained or collapsed model), since no lambda_m would then be meaningful.
inline float choose_lambda_m(const ProgressRange& r) {
  double range = 0;
  int measured = 0;
  for (std::size_t b = 0; b < r.start.size(); ++b)
    if (r.videos[b] > 0) range = std::max(range, r.start[b]), measured += r.videos[b];
  if (!(range > 0) || !std::isfinite(range))
    throw shape_error("choose_lambda_m: the progress range on " + std::to_string(measured) + " first frames is " +
                      std::to_string(range) + ", expected a finite value > 0");
  return float(range);
}

template <class Model, class S = NegativeL2>
float choose_lambda_m(const Model& model, const Matrix& text, std::span<const TrainingVideo> videos, S sim = {}) {
  return choose_lambda_m(measure_progress_range(model, text, videos, sim));
}

}  // namespace victor
