// Choosing among trained Motion Progress Evaluators from videos alone (§4.3 trains them; nothing in the paper
// says which of several seeds to keep). Two scores read S(p, l^b) along held-out motion videos:
// - the cross-video progress concordance: for two frames of *different* videos of motion b, does S(p, l^b) rank
//   them by how many steps remain? A policy is rewarded by comparing the states it visits, which start anywhere,
//   as the videos of a random-start motion set do. On the toy world, keeping the best of 3 MPEs by this score did
//   not measurably raise PPO success (issue 5's notes).
// - the progress falls: how far S(p, l^b) drops, along one video, below the best it read before. A fall is a
//   stretch of the motion where the potential pays the policy to go back (§4.4), which is where PPO's reach
//   policies stopped on the toy world. Within-video concordance says little, since nearly every MPE's progress
//   rises overall; the deepest fall is what a policy meets.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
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

struct ProgressConcordance {
  std::vector<double> per_motion;  // per row of the text table but the last (l^n); -1 where fewer than 2 videos
  double mean = -1;                // over the motions that have a value; -1 when none has
};

// One frame's reading: its steps to go in its video, S(p, l^b), and which video it is from.
struct ProgressReading {
  std::size_t to_go;
  double score;
  std::size_t video;
};

namespace detail {

// Twice the number of pairs of `r` with different steps to go whose scores agree (a tie in score counting one,
// so half of two), and the number of such pairs: O(n log n) with a Fenwick tree over score ranks, readings
// visited from the most steps to go down, so every earlier reading of another to-go group is one of a pair.
struct PairCount {
  std::uint64_t agree2 = 0, pairs = 0;
};
struct PairScratch {  // reused across calls, so scoring many videos allocates once
  std::vector<std::size_t> order, rank;
  std::vector<double> scores;
  std::vector<std::uint64_t> tree;
};
inline PairCount count_ordered_pairs(std::span<const ProgressReading> r, PairScratch& s) {
  s.order.resize(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) s.order[i] = i;
  std::sort(s.order.begin(), s.order.end(), [&](std::size_t a, std::size_t b) { return r[a].to_go > r[b].to_go; });
  s.scores.clear();
  for (const auto& x : r) s.scores.push_back(x.score);
  std::sort(s.scores.begin(), s.scores.end());
  s.scores.erase(std::unique(s.scores.begin(), s.scores.end()), s.scores.end());
  s.rank.resize(r.size());  // each reading's score rank among the distinct scores
  for (std::size_t i = 0; i < r.size(); ++i)
    s.rank[i] = std::size_t(std::lower_bound(s.scores.begin(), s.scores.end(), r[i].score) - s.scores.begin());
  s.tree.assign(s.scores.size() + 1, 0);
  auto below = [&](std::size_t k) {  // inserted readings of rank < k
    std::uint64_t n = 0;
    for (; k > 0; k -= k & (~k + 1)) n += s.tree[k];
    return n;
  };
  PairCount c;
  std::uint64_t inserted = 0;
  for (std::size_t g = 0; g < s.order.size();) {
    std::size_t end = g;
    while (end < s.order.size() && r[s.order[end]].to_go == r[s.order[g]].to_go) ++end;
    for (std::size_t i = g; i < end; ++i) {  // every inserted reading has more steps to go than this one
      const std::size_t k = s.rank[s.order[i]];
      const std::uint64_t lower = below(k), not_higher = below(k + 1);
      c.agree2 += 2 * lower + (not_higher - lower);
      c.pairs += inserted;
    }
    for (std::size_t i = g; i < end; ++i, ++inserted)
      for (std::size_t k = s.rank[s.order[i]] + 1; k < s.tree.size(); k += k & (~k + 1)) ++s.tree[k];
    g = end;
  }
  return c;
}

}  // namespace detail

// Among pairs of readings from different videos with different steps to go, the fraction whose scores are ordered
// as their steps to go are (fewer to go, higher score); a tie in score counts half. -1 when there is no such pair.
// All pairs less those within each video, each counted in O(n log n), so held-out sets of any size are cheap.
inline double cross_video_concordance(std::span<const ProgressReading> r) {
  for (std::size_t i = 0; i < r.size(); ++i)
    if (std::isnan(r[i].score))
      throw shape_error("cross_video_concordance: reading " + std::to_string(i) + " (video " +
                        std::to_string(r[i].video) + ", " + std::to_string(r[i].to_go) + " steps to go) scores NaN");
  std::vector<ProgressReading> by_video(r.begin(), r.end());
  std::stable_sort(by_video.begin(), by_video.end(), [](const auto& a, const auto& b) { return a.video < b.video; });
  detail::PairScratch scratch;
  detail::PairCount all = detail::count_ordered_pairs(by_video, scratch);
  const std::span<const ProgressReading> sorted(by_video);
  for (std::size_t v = 0; v < sorted.size();) {
    std::size_t end = v;
    while (end < sorted.size() && sorted[end].video == sorted[v].video) ++end;
    const detail::PairCount within = detail::count_ordered_pairs(sorted.subspan(v, end - v), scratch);
    all.agree2 -= within.agree2;
    all.pairs -= within.pairs;
    v = end;
  }
  return all.pairs > 0 ? double(all.agree2) / 2.0 / double(all.pairs) : -1.0;
}

struct ProgressFalls {
  std::vector<double> per_motion;  // per row of the text table but the last (l^n); -1 where the motion has no video
  double mean = -1;                // over the motions that have a value; -1 when none has
};

// The deepest drop of `scores` below the best score before it, as a share of their range (highest less lowest):
// 0 when they never fall (or are all equal), 1 when the best is followed by the worst.
inline double deepest_fall(std::span<const double> scores) {
  if (scores.empty()) return 0;
  double best = scores[0], lowest = scores[0], highest = scores[0], fall = 0;
  for (double s : scores) {
    if (std::isnan(s)) throw shape_error("deepest_fall: a score is NaN");
    best = std::max(best, s);
    fall = std::max(fall, best - s);
    lowest = std::min(lowest, s), highest = std::max(highest, s);
  }
  return highest > lowest ? fall / (highest - lowest) : 0;
}

namespace detail {

// Calls read(v, scores) for each motion video `v` of `videos` (arbitrary ones are skipped) with S(p, l^b) of
// its frames in order, scored in the model's own batches, each frame with its motion context (context_frames) as
// the trainer forms it.
template <class Model, class S, class Read>
void read_motion_progress(const Model& model, const Matrix& text, std::span<const TrainingVideo> videos, S sim,
                          Read read) {
  std::vector<ImageView> context;
  nn::Mat<typename Model::scalar_type> f, m, p;
  typename Model::tape_type tape;
  std::vector<double> scores;
  for (std::size_t v = 0; v < videos.size(); ++v) {
    const TrainingVideo& video = videos[v];
    if (video.motion == arbitrary_motion) continue;
    context_frames(video.frames, model.context_lag(), context);
    model.forward(video.frames, context, f, m, p, tape);
    const auto goal = text.row(Eigen::Index(video.motion));
    scores.clear();
    for (std::size_t t = 0; t < video.frames.size(); ++t)
      scores.push_back(double(sim(p.row(Eigen::Index(t)).template cast<float>(), goal)));
    read(v, std::span<const double>(scores));
  }
}

// The mean over the motions that have a value (>= 0); -1 when none has.
inline double mean_over_motions(const std::vector<double>& per_motion) {
  double sum = 0;
  int counted = 0;
  for (double x : per_motion)
    if (x >= 0) sum += x, ++counted;
  return counted ? sum / counted : -1.0;
}

}  // namespace detail

// Both scores of `model` on `videos` (motion videos labelled with text-table rows; arbitrary ones are skipped)
// against `text` (motion_text_table: one row per motion, l^n last), from one pass of the MPE over the frames, the
// costly part. A mean is -1 when no motion has a value: none with two videos to compare for the concordance, none
// with a video for the falls. The falls read the distances, not the potential: a deepest fall is a share of a
// video's own range, so the affine WellPosedProgress (lambda_m, chosen after training) leaves it as it is, but for
// its clamp.
struct ProgressScores {
  ProgressConcordance concordance;
  ProgressFalls falls;
};

template <class Model, class S = NegativeL2>
ProgressScores progress_scores(const Model& model, const Matrix& text, std::span<const TrainingVideo> videos,
                               S sim = {}) {
  const auto motions = std::size_t(check_motion_labels(text, videos, "progress_scores"));
  auto readings = std::vector<std::vector<ProgressReading>>(motions);
  std::vector<double> fall_sum(motions, 0.0);
  std::vector<int> count(motions, 0);
  detail::read_motion_progress(model, text, videos, sim, [&](std::size_t v, std::span<const double> scores) {
    const auto b = std::size_t(videos[v].motion);
    for (std::size_t t = 0; t < scores.size(); ++t) readings[b].push_back({scores.size() - 1 - t, scores[t], v});
    fall_sum[b] += deepest_fall(scores), ++count[b];
  });
  ProgressScores out;
  for (std::size_t b = 0; b < motions; ++b) {
    out.concordance.per_motion.push_back(cross_video_concordance(readings[b]));
    out.falls.per_motion.push_back(count[b] ? fall_sum[b] / count[b] : -1.0);
  }
  out.concordance.mean = detail::mean_over_motions(out.concordance.per_motion);
  out.falls.mean = detail::mean_over_motions(out.falls.per_motion);
  return out;
}

}  // namespace victor

