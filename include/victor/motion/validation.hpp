// Choosing among trained Motion Progress Evaluators from videos alone (§4.3 trains them; nothing in the paper
// says which of several seeds to keep). The score is the cross-video progress concordance on held-out motion
// videos: for two frames of *different* videos of motion b, does S(p, l^b) rank them by how many steps remain?
// Within one expert video nearly every MPE's progress rises, so that says little; a policy, though, is rewarded
// by comparing the states it visits, which start anywhere, as the videos of a random-start motion set do. On the
// toy world this score ranked 5 MPE instances of one video set as PPO did, but not 4 of another (issue 5's notes).
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "victor/error.hpp"
#include "victor/motion/training_video.hpp"
#include "victor/nn/parameter.hpp"
#include "victor/similarity/negative_l2.hpp"
#include "victor/tensor.hpp"

namespace victor {

struct ProgressConcordance {
  std::vector<double> per_motion;  // per row of the text table but the last (l^n); -1 where fewer than 2 videos
  double mean = 0;                 // over the motions that have a value
};

// One frame's reading: its steps to go in its video, S(p, l^b), and which video it is from.
struct ProgressReading {
  std::size_t to_go;
  double score;
  std::size_t video;
};

// Among pairs of readings from different videos with different steps to go, the fraction whose scores are ordered
// as their steps to go are (fewer to go, higher score); a tie in score counts half. -1 when there is no such pair.
inline double cross_video_concordance(std::span<const ProgressReading> r) {
  double agree = 0, pairs = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    for (std::size_t j = i + 1; j < r.size(); ++j) {
      if (r[i].video == r[j].video || r[i].to_go == r[j].to_go) continue;
      pairs += 1;
      const double gain = (r[i].to_go < r[j].to_go) ? r[i].score - r[j].score : r[j].score - r[i].score;
      agree += gain > 0 ? 1.0 : gain == 0 ? 0.5 : 0.0;
    }
  return pairs > 0 ? agree / pairs : -1.0;
}

// The concordance of `model` on `videos` (motion videos labelled with text-table rows; arbitrary ones are skipped)
// against `text` (motion_text_table: one row per motion, l^n last). Frames are scored in the model's own batches,
// with a motion context as the trainer forms it (the frame context_lag() earlier, the first where there is none).
template <class Model, class S = NegativeL2>
ProgressConcordance progress_concordance(const Model& model, const Matrix& text, std::span<const TrainingVideo> videos,
                                         S sim = {}) {
  using T = typename Model::scalar_type;
  const int motions = int(text.rows()) - 1;
  if (motions < 1) throw shape_error("progress_concordance: the text table needs a motion row and l^n, got " +
                                     std::to_string(text.rows()) + " rows");
  auto readings = std::vector<std::vector<ProgressReading>>(std::size_t(motions));
  std::vector<ImageView> context;
  nn::Mat<T> f, m, p;
  typename Model::tape_type tape;
  for (std::size_t v = 0; v < videos.size(); ++v) {
    const TrainingVideo& video = videos[v];
    if (video.motion == arbitrary_motion) continue;
    if (video.motion < 0 || video.motion >= motions)
      throw shape_error("progress_concordance: video " + std::to_string(v) + " has motion " + std::to_string(video.motion) +
                        ", not a row of the text table (0.." + std::to_string(motions - 1) + ")");
    const std::size_t lag = model.context_lag(), n = video.frames.size();
    context.clear();
    if (lag)
      for (std::size_t t = 0; t < n; ++t) context.push_back(video.frames[t >= lag ? t - lag : 0]);
    model.forward(video.frames, context, f, m, p, tape);
    const auto goal = text.row(Eigen::Index(video.motion));
    for (std::size_t t = 0; t < n; ++t)
      readings[std::size_t(video.motion)].push_back(
          {n - 1 - t, double(sim(p.row(Eigen::Index(t)).template cast<float>(), goal)), v});
  }
  ProgressConcordance out;
  int counted = 0;
  for (const auto& r : readings) {
    out.per_motion.push_back(cross_video_concordance(r));
    if (out.per_motion.back() >= 0) out.mean += out.per_motion.back(), ++counted;
  }
  if (counted == 0) throw shape_error("progress_concordance: no motion has two videos to compare");
  out.mean /= counted;
  return out;
}

}  // namespace victor

