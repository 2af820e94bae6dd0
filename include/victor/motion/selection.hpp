// How the Motion Progress Evaluator picks motion* among the detected stage's candidates (§4.3): the paper's
// per-frame argmax of S(m, l^mo), or, beyond the paper, a filter over the frames one environment has shown.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "victor/error.hpp"
#include "victor/motion/progress.hpp"
#include "victor/observation.hpp"

namespace victor {

// The paper's rule: every frame on its own, motion* = argmax_c S(m, l^mo_c). Remembers nothing.
struct PerFrameSelection {
  struct state_type {};

  int operator()(std::span<const float> similarity, StageIndex, state_type&) const {
    return int(std::max_element(similarity.begin(), similarity.end()) - similarity.begin());
  }
};

// Beyond the paper: an environment does one motion for many frames, and one frame cannot always tell two
// motions apart (a motion's last frame is its successor's first; a block just placed looks like one about to
// be grasped). So the candidates are the hidden states of a sticky Markov chain (each frame, with probability
// `stickiness` the robot keeps its motion, otherwise it is at any candidate alike), each frame's evidence is
// exp(S(m, l^mo_c) / temperature) (the likelihood the InfoNCE objective L_mcn trains), and motion* is the argmax
// of the forward-filtered belief. The belief restarts, uniform, whenever the stage changes. Stickiness 0 is
// the paper's per-frame argmax.
//
// Also beyond the paper, `in_order`: a stage's motions are done in their order (§4.1), so they are read in it.
// The rule's pick is motion* when it is at most one past the furthest motion read in the stage (so any earlier
// motion, or the next); otherwise motion* stays the last frame's. So the stage is entered at its first motion:
// the frame just after a stage change is one no motion video shows (the gripper is where the last stage left it),
// and there the motion head can read the stage's last motion, a spike of the potential that the policy loses
// again by moving on. And a gripper parked where a later motion ends (the empty gripper at the handle of the
// drawer just opened, where "place the blue block down to the drawer" ends) reads the motion it has reached.
//
// With in_order, `advance_bar` (one distance per MotionId, from advance_bars) also holds the step past the
// furthest motion read until a frame has read that motion within its bar: -S(p, l^b) <= advance_bar[b], which
// the evaluator reports through progressed(). The empty gripper beside the blue block, short of it, then reads
// "reach the blue block", not the next motion "lift the grasped blue block" (the escape probe's wall tops at
// "reach the blue block" read lift in 50 of 93 on video set 0; issue 5's notes). Empty: no bar.
struct FilteredSelection {
  float stickiness = 0.6f;
  float temperature = 1.0f;
  bool in_order = false;
  std::vector<float> advance_bar;
  // With advance_bar: a frame that reads the furthest motion farther than lapse_bar[b] (>= advance_bar[b])
  // un-meets its bar, so a gripper that was at the block and left must come back before lift may be read.
  // Empty: once met, met.
  std::vector<float> lapse_bar;

  struct state_type {
    StageIndex stage = -1;  // the stage the belief is over; -1 before the first frame
    std::vector<float> belief;
    int reached = -1;   // with in_order: the furthest candidate read in the stage
    int read = 0;       // with in_order: motion* of the last frame
    bool done = false;  // with advance_bar: a frame has read the furthest motion within its bar
  };

  int operator()(std::span<const float> similarity, StageIndex stage, state_type& st) const {
    const std::size_t k = similarity.size();
    if (st.stage != stage || st.belief.size() != k) {
      if (!(stickiness >= 0 && stickiness < 1) || !(temperature > 0))
        throw error("FilteredSelection: stickiness must lie in [0, 1) and temperature be > 0, got " +
                    std::to_string(stickiness) + " and " + std::to_string(temperature));
      if (!advance_bar.empty() && !in_order) throw error("FilteredSelection: advance_bar needs in_order");
      if (!lapse_bar.empty() && lapse_bar.size() != advance_bar.size())
        throw error("FilteredSelection: lapse_bar has " + std::to_string(lapse_bar.size()) +
                    " motions, expected advance_bar's " + std::to_string(advance_bar.size()));
      for (std::size_t b = 0; b < lapse_bar.size(); ++b)
        if (!(lapse_bar[b] >= advance_bar[b]))  // nearer than the bar, every frame that misses the bar would lapse
          throw error("FilteredSelection: motion " + std::to_string(b) + "'s lapse_bar " +
                      std::to_string(lapse_bar[b]) + " is inside its advance_bar " + std::to_string(advance_bar[b]) +
                      ", expected a distance at or beyond it");
      st.stage = stage;
      st.belief.assign(k, 1.0f / float(k));
      st.reached = -1, st.read = 0, st.done = false;
    }
    const float top = *std::max_element(similarity.begin(), similarity.end());
    const float anywhere = (1.0f - stickiness) / float(k);
    float total = 0;
    for (std::size_t c = 0; c < k; ++c) {
      // Predict (keep the motion, or land on any candidate), then weigh by the frame's evidence; the evidence
      // of the best candidate is 1 and every prior is at least `anywhere`, so the sum never underflows.
      st.belief[c] = (stickiness * st.belief[c] + anywhere) * std::exp((similarity[c] - top) / temperature);
      total += st.belief[c];
    }
    for (float& b : st.belief) b /= total;
    const int pick = int(std::max_element(st.belief.begin(), st.belief.end()) - st.belief.begin());
    if (!in_order) return pick;
    const bool may_advance = advance_bar.empty() || st.reached < 0 || st.done;
    if (pick <= st.reached || (pick == st.reached + 1 && may_advance)) {
      if (pick > st.reached) st.reached = pick, st.done = false;
      st.read = pick;
    }
    return st.read;
  }

  // The evaluator's report after each frame: S(p, l^b) at motion* b, -infinity where no motion was confident.
  void progressed(float s, MotionId b, state_type& st) const {
    if (advance_bar.empty()) return;
    if (b < 0 || std::size_t(b) >= advance_bar.size())
      throw shape_error("FilteredSelection: motion " + std::to_string(b) + " is outside the " +
                        std::to_string(advance_bar.size()) + " motions of advance_bar");
    if (st.read != st.reached) return;
    if (-s <= advance_bar[std::size_t(b)]) st.done = true;
    else if (!lapse_bar.empty() && std::isfinite(s) && -s > lapse_bar[std::size_t(b)]) st.done = false;
  }
};

// Each motion's bar for FilteredSelection::advance_bar: the distance a fraction `progress` of the way from its
// mean start to its mean end on the training videos, end_b + (1 - progress)(start_b - end_b); at 1 a motion
// must be read as near its text as its videos end on average. The bar is per motion because motions' videos end at
// different distances from their texts, so no single reading of progress marks every motion's end. Throws
// victor::shape_error as check_progress_range does and for `progress` outside (0, 1].
inline std::vector<float> advance_bars(const ProgressRange& r, float progress) {
  if (!(progress > 0 && progress <= 1))
    throw shape_error("advance_bars: progress is " + std::to_string(progress) + ", expected a value in (0, 1]");
  check_progress_range(r, "advance_bars");
  std::vector<float> bar;
  for (std::size_t b = 0; b < r.start.size(); ++b)
    bar.push_back(float(r.end[b] + (1 - double(progress)) * (r.start[b] - r.end[b])));
  return bar;
}

// `selection` with advance_bar from advance_bars(r, progress) when progress > 0, and lapse_bar from
// advance_bars(r, lapse) when lapse > 0 too; unchanged (no bar) at progress 0. Throws victor::shape_error for a
// lapse without a bar or not below it.
inline FilteredSelection with_advance_bars(FilteredSelection selection, const ProgressRange& r, float progress,
                                           float lapse = 0) {
  if (lapse != 0 && !(progress > lapse))
    throw shape_error("with_advance_bars: lapse " + std::to_string(lapse) + " needs a progress above it, got " +
                      std::to_string(progress));
  if (progress != 0) selection.advance_bar = advance_bars(r, progress);
  if (lapse != 0) selection.lapse_bar = advance_bars(r, lapse);
  return selection;
}

}  // namespace victor
