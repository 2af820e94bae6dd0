// The three InfoNCE objectives of the Motion Progress Evaluator (§4.3, eqs. for L_tcn, L_mcn, L_lfcn and
// L_total) on a batch of frame triplets, with their exact gradients; the similarity S is the policy.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>

#include "victor/error.hpp"
#include "victor/nn/parameter.hpp"

namespace victor {

// λ1, λ2, λ3 of L_total; 0 drops a term (the ablation of Table 5).
// Beyond the paper, `anchor` weighs L_anchor, which pins the progress reading to a target known from the video
// alone: sum over motion frames of ((R + S(p, l^b)) / R - done)², with R = `anchor_range` in the similarity's
// units, so that WellPosedProgress{R} reads `done`. The trainer gives `done` as the fraction of the video
// elapsed or, with MpeTrainConfig::anchor_to_go, as how little of the motion remains. L_lfcn only orders a
// video's frames, which leaves the distance at a motion's goal free to differ from one scene to the next; the
// anchor makes the same progress read the same everywhere. 0 keeps the paper's L_total.
// The rl `victor` reward takes the to-go target at weight 4 (victor_training, with its PPO figures); the elapsed
// target did not beat L_total under PPO (issue 5's notes).
// Also beyond the paper, `progress_contrast` weighs L_pcn, a two-way InfoNCE on the progress embedding of the
// triplet's latest frame k: S(p_k, l^b) against S(p_k, l^{≠b}), the negative L_mcn draws. L_lfcn orders a
// video's frames against its own text only, so nothing keeps the goal of one motion from reading as high
// progress towards another's: on the toy world the box read as nearly reaching the drawer handle (issue 5's
// field probe). Only frame k, since frame i may be the goal of the motion before b. Negatives drawn outside the
// stage rivals lost pick on both video sets measured, so it shares L_mcn's. 0 keeps the paper's L_total, as the
// rl `victor` reward does: at weight 1 PPO's 4-task success sum rose on 4 of 5 video sets (mean 1.77 against
// 1.52), a change within the spread between sets (issue 5's notes; experiment --progress-contrast).
struct MpeLossWeights {
  double tcn = 1, mcn = 1, lfcn = 1;
  double anchor = 0;
  double anchor_range = 16;
  double progress_contrast = 0;
};

// One sampled video of the batch: rows 3b, 3b+1, 3b+2 of the embeddings are its frames i < j < k.
// `positive` is the row of l^b in the text matrix, `negative` that of l^{≠b}. An arbitrary-movement
// video's l^b is l^n ("arbitrary movement") and its negative a motion's description.
struct TripletLabel {
  int positive = 0;
  int negative = 0;
  bool motion_video = true;  // false for the N arbitrary-movement videos: they enter L_mcn only
  std::array<float, 3> done{0, 0.5f, 1};  // L_anchor's target for frames i, j, k (MpeTrainer: elapsed or to go)
};

template <class T>
struct MpeLosses {
  T tcn = 0, mcn = 0, lfcn = 0, anchor = 0, pcn = 0, total = 0;
};

namespace detail {

template <class T>
T softplus(T z) {  // log(1 + e^z), stable for either sign
  return std::max(z, T(0)) + std::log1p(std::exp(-std::abs(z)));
}
template <class T>
T sigmoid(T z) {
  return z >= 0 ? T(1) / (T(1) + std::exp(-z)) : std::exp(z) / (T(1) + std::exp(z));
}

// -log(e^a / (e^a + e^c)) = softplus(c - a); adds dL/da·∂a and dL/dc·∂c into the gradient rows.
template <class T>
T two_way_nce(T a, T c, T& da, T& dc) {
  const T g = sigmoid(c - a);
  da = -g;
  dc = g;
  return softplus(c - a);
}

// grad_a += w ∂S/∂a, grad_b += w ∂S/∂b for rows a, b (b may be a frozen text row: pass null).
template <class S, class T>
void add_similarity_gradient(const S& sim, const nn::Mat<T>& A, Eigen::Index ra, const nn::Mat<T>& Bm,
                             Eigen::Index rb, T w, nn::Mat<T>& gA, nn::Mat<T>* gB) {
  Eigen::Matrix<T, 1, Eigen::Dynamic> ga, gb;
  sim.gradient(A.row(ra), Bm.row(rb), ga, gb);
  gA.row(ra) += w * ga;
  if (gB) gB->row(rb) += w * gb;
}

// Two-way InfoNCE of embedding row `row` of E against text rows `positive` and `negative` (L_mcn, L_pcn); adds
// weight · its gradient into dE (the text is frozen) and returns the unweighted loss.
template <class S, class T>
T add_text_contrast(const S& sim, const nn::Mat<T>& E, Eigen::Index row, const nn::Mat<T>& text,
                    Eigen::Index positive, Eigen::Index negative, T weight, nn::Mat<T>& dE) {
  T da, dc;
  const T loss = two_way_nce(sim(E.row(row), text.row(positive)), sim(E.row(row), text.row(negative)), da, dc);
  add_similarity_gradient(sim, E, row, text, positive, weight * da, dE, static_cast<nn::Mat<T>*>(nullptr));
  add_similarity_gradient(sim, E, row, text, negative, weight * dc, dE, static_cast<nn::Mat<T>*>(nullptr));
  return loss;
}

}  // namespace detail

// Computes λ1 L_tcn + λ2 L_mcn + λ3 L_lfcn (+ λ4 L_anchor + λ5 L_pcn) as the paper's sums (not means) over the
// batch and writes dL/dF, dL/dM, dL/dP (resized, overwritten). F, M, P: 3·videos rows; text: one row per description.
template <class S, class T>
MpeLosses<T> mpe_losses(const S& sim, const nn::Mat<T>& F, const nn::Mat<T>& M, const nn::Mat<T>& P,
                        const nn::Mat<T>& text, std::span<const TripletLabel> videos, const MpeLossWeights& w,
                        nn::Mat<T>& dF, nn::Mat<T>& dM, nn::Mat<T>& dP) {
  const Eigen::Index rows = Eigen::Index(3 * videos.size());
  if (F.rows() != rows || M.rows() != rows || P.rows() != rows)
    throw shape_error("mpe_losses: " + std::to_string(videos.size()) + " videos need " + std::to_string(rows) +
                      " embedding rows, got f " + std::to_string(F.rows()) + ", m " + std::to_string(M.rows()) +
                      ", p " + std::to_string(P.rows()));
  dF.setZero(F.rows(), F.cols());
  dM.setZero(M.rows(), M.cols());
  dP.setZero(P.rows(), P.cols());
  MpeLosses<T> L;
  const T l1 = T(w.tcn), l2 = T(w.mcn), l3 = T(w.lfcn), l4 = T(w.anchor), l5 = T(w.progress_contrast),
          R = T(w.anchor_range);
  if (l4 != T(0) && !(R > T(0)))
    throw shape_error("mpe_losses: anchor_range must be > 0, got " + std::to_string(w.anchor_range));
  for (std::size_t b = 0; b < videos.size(); ++b) {
    const TripletLabel& v = videos[b];
    if (v.positive < 0 || v.positive >= text.rows() || v.negative < 0 || v.negative >= text.rows())
      throw shape_error("mpe_losses: video " + std::to_string(b) + " names text rows " + std::to_string(v.positive) +
                        " and " + std::to_string(v.negative) + ", there are " + std::to_string(text.rows()));
    const Eigen::Index i = Eigen::Index(3 * b), j = i + 1, k = i + 2;

    // L_tcn: frames (i, j) and (j, k) are positives, (i, k) the negative, on base embeddings.
    if (v.motion_video && l1 != T(0)) {
      const T c = sim(F.row(i), F.row(k));
      for (auto [x, y] : {std::pair{i, j}, std::pair{j, k}}) {
        T da, dc;
        L.tcn += detail::two_way_nce(sim(F.row(x), F.row(y)), c, da, dc);
        detail::add_similarity_gradient(sim, F, x, F, y, l1 * da, dF, &dF);
        detail::add_similarity_gradient(sim, F, i, F, k, l1 * dc, dF, &dF);
      }
    }
    // L_mcn: each frame's motion embedding against l^b (positive) and l^{≠b} (negative).
    if (l2 != T(0)) {
      for (Eigen::Index x : {i, j, k})
        L.mcn += detail::add_text_contrast(sim, M, x, text, v.positive, v.negative, l2, dM);
    }
    // The progress terms L_lfcn and L_anchor both read S(p_x, l^b) of the three frames; their gradients share
    // one pass through the similarity.
    if (v.motion_video && (l3 != T(0) || l4 != T(0))) {
      const T s[3] = {sim(P.row(i), text.row(v.positive)), sim(P.row(j), text.row(v.positive)),
                      sim(P.row(k), text.row(v.positive))};
      T dS[3] = {0, 0, 0};
      // L_lfcn: softmax over S(p_i, l^b), S(p_j, l^b), S(p_k, l^b) with the latest frame k as the target.
      if (l3 != T(0)) {
        const T top = std::max({s[0], s[1], s[2]});
        const T z = std::exp(s[0] - top) + std::exp(s[1] - top) + std::exp(s[2] - top);
        L.lfcn += top + std::log(z) - s[2];
        for (int x = 0; x < 3; ++x) dS[x] += l3 * (std::exp(s[x] - top) / z - (x == 2 ? T(1) : T(0)));
      }
      // L_anchor: the well-posed progress of each frame against its target.
      if (l4 != T(0))
        for (int x = 0; x < 3; ++x) {
          const T e = (R + s[x]) / R - T(v.done[std::size_t(x)]);
          L.anchor += e * e;
          dS[x] += l4 * 2 * e / R;
        }
      for (int x = 0; x < 3; ++x)
        detail::add_similarity_gradient(sim, P, i + x, text, v.positive, dS[x], dP, static_cast<nn::Mat<T>*>(nullptr));
    }
    // L_pcn: the latest frame's progress embedding nearer l^b than another motion's description.
    if (v.motion_video && l5 != T(0))
      L.pcn += detail::add_text_contrast(sim, P, k, text, v.positive, v.negative, l5, dP);
  }
  L.total = l1 * L.tcn + l2 * L.mcn + l3 * L.lfcn + l4 * L.anchor + l5 * L.pcn;
  return L;
}

}  // namespace victor
