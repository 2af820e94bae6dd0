// Choosing lambda_m from a trained Motion Progress Evaluator (§4.4, Appendix D): the paper picks it as "the
// biggest range of the progress (embedding distance from language to motion)", so that a later motion's
// potential starts above an earlier one's. Here that range is the largest, over motions, of the mean -S(p, l^b)
// at the first frame of motion b's videos, where the motion is not yet begun: WellPosedProgress{lambda_m} then
// reads about 0 at the start of the longest-range motion and 1 at the end of any, whatever the scale of the
// text embeddings. Table 14's 36 fits its embeddings, not every model's.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "victor/error.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/motion/training_video.hpp"
#include "victor/nn/parameter.hpp"
#include "victor/similarity/negative_l2.hpp"
#include "victor/tensor.hpp"

namespace victor {

// `videos`: motion videos labelled with rows of `text` (motion_text_table: one row per motion, l^n last);
// arbitrary-movement videos are skipped. Throws victor::shape_error for a label outside the table, and when no
// video gives a positive range (an untrained or collapsed model), since no lambda_m would then be meaningful.
template <class Model, class S = NegativeL2>
float choose_lambda_m(const Model& model, const Matrix& text, std::span<const TrainingVideo> videos, S sim = {}) {
  using T = typename Model::scalar_type;
  const int motions = check_motion_labels(text, videos, "choose_lambda_m");
  std::vector<ImageView> first;
  std::vector<int> label;
  for (std::size_t v = 0; v < videos.size(); ++v) {
    const TrainingVideo& video = videos[v];
    if (video.motion == arbitrary_motion) continue;
    if (video.frames.empty()) throw shape_error("choose_lambda_m: video " + std::to_string(v) + " has no frames");
    first.push_back(video.frames.front());
    label.push_back(video.motion);
  }
  if (first.empty()) throw shape_error("choose_lambda_m: no motion video to measure the progress range on");
  // A first frame's motion context is itself (context_index(0, lag) = 0), so the frames are their own context.
  nn::Mat<T> f, m, p;
  typename Model::tape_type tape;
  model.forward(first, model.context_lag() ? std::span<const ImageView>(first) : std::span<const ImageView>(), f, m, p,
                tape);
  std::vector<double> sum(std::size_t(motions), 0.0), count(std::size_t(motions), 0.0);
  for (std::size_t i = 0; i < first.size(); ++i) {
    const auto b = std::size_t(label[i]);
    sum[b] -= double(sim(p.row(Eigen::Index(i)).template cast<float>(), text.row(Eigen::Index(b))));
    count[b] += 1;
  }
  double range = 0;
  for (std::size_t b = 0; b < sum.size(); ++b)
    if (count[b] > 0) range = std::max(range, sum[b] / count[b]);
  if (!(range > 0) || !std::isfinite(range))
    throw shape_error("choose_lambda_m: the progress range on " + std::to_string(first.size()) +
                      " first frames is " + std::to_string(range) + ", expected a finite value > 0");
  return float(range);
}

}  // namespace victor
