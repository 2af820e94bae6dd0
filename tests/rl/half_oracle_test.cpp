// Tests for the halves of the ceiling (half_oracle.hpp): over a stand-in learned evaluator whose readings are
// known, `oracle motion` keeps the annotated motion and the learned progress of it, `oracle progress` the learned
// motion* with the annotation's progress of that motion. experiment_test checks them inside the zoo's pipeline.
#include <catch2/catch.hpp>

#include <algorithm>
#include <optional>
#include <span>
#include <vector>

#include "rewards/half_oracle.hpp"
#include "rewards/victor_models.hpp"

namespace rl = victor::rl;
namespace tw = victor::toyworld;
using victor::MotionAnnotation;
using victor::MotionEstimate;
using victor::Observation;
using victor::StageIndex;

namespace {

// A learned evaluator whose motion* is `read`, or the motion it was given (GivenSelection's state), with
// progress 0.1 * (motion* + 1) and confidence 0.5; it counts the observations it has read.
struct StandIn {
  struct task_type {};
  struct workspace_type {
    std::vector<rl::GivenSelection::state_type> memory;
    std::size_t read_count = 0;
  };
  int read = 0;

  task_type prepare(const victor::TaskKnowledge&) const { return {}; }
  workspace_type make_workspace(const task_type&, std::size_t n) const {
    workspace_type ws;
    ws.memory.assign(n, {});
    return ws;
  }
  void evaluate(const task_type&, std::span<const Observation> obs, std::span<const StageIndex>,
                std::span<MotionEstimate> out, workspace_type& ws) const {
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const int m = i < ws.memory.size() && ws.memory[i].given >= 0 ? ws.memory[i].given : read;
      out[i] = {m, 0.1f * float(m + 1), 0.5f};
    }
    ws.read_count += obs.size();
  }
};

// "move the blue block to the drawer": one stage of several motions.
const victor::TaskKnowledge& one_stage() {
  static const victor::TaskKnowledge k = rl::toy_task_knowledge(tw::task_index("move the blue block to the drawer"));
  return k;
}

// Estimates of `half` over StandIn{read} for one observation annotated with each of `annotations` (nullopt: none),
// all at stage 0, in a workspace made for `workspace_size` observations.
template <rl::OracleHalf Half>
std::vector<MotionEstimate> estimates(int read, const std::vector<std::optional<MotionAnnotation>>& annotations,
                                      std::size_t workspace_size) {
  const rl::HalfOracleEvaluator<Half, StandIn> half(StandIn{read});
  const auto task = half.prepare(one_stage());
  auto ws = half.make_workspace(task, workspace_size);
  std::vector<Observation> obs(annotations.size());
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i].motion = annotations[i] ? &*annotations[i] : nullptr;
  const std::vector<StageIndex> stages(obs.size(), 0);
  std::vector<MotionEstimate> out(obs.size());
  half.evaluate(task, obs, stages, out, ws);
  CHECK(ws.learned.read_count == obs.size());
  return out;
}

}  // namespace

TEST_CASE("GivenSelection takes the given candidate, the argmax without one, and refuses one past the stage",
          "[half-oracle]") {
  const rl::GivenSelection pick;
  const std::vector<float> similarity = {-3.f, -1.f, -2.f};
  CHECK(pick(similarity, 0, {}) == 1);
  CHECK(pick(similarity, 0, {.given = 2}) == 2);
  CHECK(pick(similarity, 0, {.given = 0}) == 0);
  CHECK_THROWS_WITH(pick(similarity, 4, {.given = 3}),
                    Catch::Contains("candidate 3 was given") && Catch::Contains("stage 4 has 3"));
}

TEST_CASE("oracle motion: the annotated motion with the learned progress of it", "[half-oracle]") {
  const auto& motions = one_stage().stages.at(0).motions;
  REQUIRE(motions.size() >= 3);
  victor::MotionId outside = 0;  // a motion of no candidate of the stage
  while (std::find(motions.begin(), motions.end(), outside) != motions.end()) ++outside;
  const std::vector<std::optional<MotionAnnotation>> at = {
      MotionAnnotation{motions[2], 0.7f}, MotionAnnotation{motions[0], 0.2f}, std::nullopt,
      MotionAnnotation{outside, 0.4f}};
  for (std::size_t workspace : {at.size(), std::size_t(1)}) {  // 1: another batch, in a fresh memory
    INFO("workspace made for " << workspace);
    const auto out = estimates<rl::OracleHalf::motion>(1, at, workspace);
    CHECK(out[0].motion == 2);  // not the learned reading, 1
    CHECK(out[0].progress == Approx(0.3f));  // the learned progress of motion 2, not the annotated 0.7
    CHECK(out[0].confidence == 1);  // the annotation's, not the learned 0.5
    CHECK(out[1].motion == 0);
    CHECK(out[1].progress == Approx(0.1f));
    for (std::size_t i : {2, 3}) {  // no annotation, or one of no candidate: the oracle's unconfident frame
      CHECK(out[i].motion == 0);
      CHECK(out[i].progress == 0);
      CHECK(out[i].confidence == 0);
    }
  }
}

TEST_CASE("oracle progress: the learned motion with the annotation's progress of it", "[half-oracle]") {
  const auto& motions = one_stage().stages.at(0).motions;
  REQUIRE(motions.size() >= 3);
  const std::vector<std::optional<MotionAnnotation>> at = {
      MotionAnnotation{motions[2], 0.7f}, MotionAnnotation{motions[1], 0.6f}, MotionAnnotation{motions[0], 0.2f},
      std::nullopt};
  const auto out = estimates<rl::OracleHalf::progress>(1, at, at.size());
  for (const MotionEstimate& e : out) {
    CHECK(e.motion == 1);  // motion* and its confidence are the learned ones
    CHECK(e.confidence == 0.5f);
  }
  CHECK(out[0].progress == 1);  // read before the annotated motion: done
  CHECK(out[1].progress == 0.6f);  // read at it: the annotated progress
  CHECK(out[2].progress == 0);  // read past it
  CHECK(out[3].progress == 0);  // no annotation
}
