// How the Motion Progress Evaluator picks motion* among the detected stage's candidates (§4.3): the paper's
// per-frame argmax of S(m, l^mo), or, beyond the paper, a filter over the frames one environment has shown.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "victor/error.hpp"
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
struct FilteredSelection {
  float stickiness = 0.6f;
  float temperature = 1.0f;
  bool in_order = false;

  struct state_type {
    StageIndex stage = -1;  // the stage the belief is over; -1 before the first frame
    std::vector<float> belief;
    int reached = -1;  // with in_order: the furthest candidate read in the stage
    int read = 0;      // with in_order: motion* of the last frame
  };

  int operator()(std::span<const float> similarity, StageIndex stage, state_type& st) const {
    const std::size_t k = similarity.size();
    if (st.stage != stage || st.belief.size() != k) {
      if (!(stickiness >= 0 && stickiness < 1) || !(temperature > 0))
        throw error("FilteredSelection: stickiness must lie in [0, 1) and temperature be > 0, got " +
                    std::to_string(stickiness) + " and " + std::to_string(temperature));
      st.stage = stage;
      st.belief.assign(k, 1.0f / float(k));
      st.reached = -1, st.read = 0;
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
    if (pick <= st.reached + 1) st.read = pick, st.reached = std::max(st.reached, pick);
    return st.read;
  }
};

}  // namespace victor
