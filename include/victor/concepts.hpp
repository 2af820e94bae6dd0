// Every policy contract of victor, one C++20 concept per role, built from small named concepts.
// Policies hold hyper-parameters; anything that changes during a run lives in the state or
// workspace objects the concepts name, so one const policy can serve many threads.
#pragma once

#include <concepts>
#include <cstddef>
#include <span>
#include <string>

#include "victor/knowledge/task_knowledge.hpp"
#include "victor/observation.hpp"
#include "victor/tensor.hpp"

namespace victor {

// ---- encoders (the CLIP towers, a small trainable pixel encoder, precomputed features) ----

// Has a fixed embedding width.
template <class E>
concept HasEmbeddingDim = requires(const E& e) {
  { e.dim() } -> std::convertible_to<std::size_t>;
};

// Maps a batch of frames to a batch × dim() matrix (resizing `out`); const and thread-safe.
template <class E>
concept ImageEncoder = HasEmbeddingDim<E> && requires(const E& e, std::span<const ImageView> batch, Matrix& out) {
  e.encode(batch, out);
};

// Maps a batch of strings to a batch × dim() matrix (resizing `out`); const and thread-safe.
template <class E>
concept TextEncoder = HasEmbeddingDim<E> && requires(const E& e, std::span<const std::string> texts, Matrix& out) {
  e.encode(texts, out);
};

// ---- similarity S (§4.3: the paper uses negative L2) ----

template <class S>
concept SimilarityFunction = requires(const S& s, const RowVector& a, const RowVector& b, const Matrix& A,
                                      const Matrix& B, Vector& v, Matrix& out, RowVector& ga, RowVector& gb) {
  { s(a, b) } -> std::convertible_to<float>;  // S(a, b) of two row vectors
  s.rowwise(A, B, v);                          // v_i = S(A_i, B_i)
  s.pairwise(A, B, out);                       // out_ij = S(A_i, B_j)
  s.gradient(a, b, ga, gb);                    // ga = dS/da, gb = dS/db, for training
};

// ---- object states and stage matching (§4.2) ----

// Per-run state of a policy: created at the start of an episode, carried between steps.
template <class P>
concept HasRunState = requires { typename P::state_type; } && std::default_initializable<typename P::state_type> &&
                      std::copyable<typename P::state_type>;

// Produces every object's state (or unknown_state) for a batch of observations:
// ground truth, or detector boxes -> crops -> object-state classifier.
template <class D>
concept StateEstimator = requires(const D& d, std::span<const Observation> obs, std::span<ObjectStates> out,
                                  const Schema& schema, typename D::workspace_type& ws, std::size_t n) {
  typename D::workspace_type;  // scratch for a batch, reused across steps
  { d.make_workspace(schema, n) } -> std::same_as<typename D::workspace_type>;
  d.estimate(obs, out, ws);
};

// Maps the task knowledge and the current object states to a stage, 0..#stages.
template <class R>
concept StageMatchingRule = HasRunState<R> && requires(const R& r, const TaskKnowledge& k, const ObjectStates& s,
                                                       typename R::state_type& st) {
  { r.match(k, s, st) } -> std::convertible_to<StageIndex>;
};

// ---- motion and progress (§4.3) ----

// Turns S(m, l^motion*) and S(m, l^n) into the confidence compared with lambda_c.
template <class C>
concept ConfidenceRule = requires(const C& c, float s_star, float s_n) {
  { c(s_star, s_n) } -> std::convertible_to<float>;
};

// Estimates the motion within the detected stage and its progress for a batch of observations.
// `prepare` runs once per task (e.g. caches the text embedding of every motion and of l^n).
template <class E>
concept MotionEvaluator = requires(const E& e, const TaskKnowledge& k, const typename E::task_type& t,
                                   std::span<const Observation> obs, std::span<const StageIndex> stages,
                                   std::span<MotionEstimate> out, typename E::workspace_type& ws, std::size_t n) {
  typename E::task_type;       // per-task cache, immutable once prepared
  typename E::workspace_type;  // scratch for a batch, reused across steps
  { e.prepare(k) } -> std::same_as<typename E::task_type>;
  { e.make_workspace(t, n) } -> std::same_as<typename E::workspace_type>;
  e.evaluate(t, obs, stages, out, ws);
};

// ---- potential (§4.4) ----

// phi(o_t) from the detected stage and motion estimate.
template <class P>
concept PotentialFormula = requires(const P& p, const TaskKnowledge& k, StageIndex stage, const MotionEstimate& m) {
  { p(k, stage, m) } -> std::convertible_to<float>;
  { p.maximum(k) } -> std::convertible_to<float>;  // phi at the goal
};

}  // namespace victor
