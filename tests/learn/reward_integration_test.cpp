// The learned MPE inside the lead's RewardModel in place of the oracle (§4.3 inference, §4.4 potential):
// it satisfies MotionEvaluator, follows the motions of a composed video, and phi rises with time.
#include <algorithm>
#include <numeric>

#include <catch2/catch.hpp>

#include "learn_config.hpp"
#include "synthetic_videos.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/motion/evaluator.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/motion/text_table.hpp"
#include "victor/motion/trainer.hpp"
#include "victor/reward/reward_model.hpp"

using namespace victor;

namespace {

using Model = MotionProgressModel<PixelEncoder<float>>;
using Evaluator = MotionProgressEvaluator<Model, HashTextEncoder>;
using PaperEvaluator = MotionProgressEvaluator<Model, HashTextEncoder, NegativeL2, PaperConfidence, PaperProgress>;
static_assert(MotionEvaluator<Evaluator>);
static_assert(MotionEvaluator<PaperEvaluator>);

double spearman(const std::vector<float>& y) {
  auto ranks = [](const std::vector<float>& v) {
    std::vector<std::size_t> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](auto a, auto b) { return v[a] < v[b]; });
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < idx.size();) {  // average ranks of ties
      std::size_t j = i;
      while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
      for (std::size_t k = i; k <= j; ++k) r[idx[k]] = (double(i) + double(j)) / 2;
      i = j + 1;
    }
    return r;
  };
  std::vector<float> t(y.size());
  std::iota(t.begin(), t.end(), 0.0f);
  const auto a = ranks(y), b = ranks(t);
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / a.size(), mb = (b.size() - 1) / 2.0;
  double num = 0, da = 0, db = 0;
  for (std::size_t i = 0; i < a.size(); ++i) num += (a[i] - ma) * (b[i] - mb), da += (a[i] - ma) * (a[i] - ma), db += (b[i] - mb) * (b[i] - mb);
  return da > 0 && db > 0 ? num / std::sqrt(da * db) : 0;
}

}  // namespace

TEST_CASE("the learned MPE drives a RewardModel: motions of the stage and a rising potential", "[learn][reward]") {
  const test::SyntheticVideos train(1, 24, 16), held_out(7, 1, 0);
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*schema, text);
  nn::Rng rng(4);
  Model model(PixelEncoder<float>({.input = 16, .hidden = {64}, .dim = 32}, rng), text.dim(), {.hidden = {32}}, rng);
  MpeTrainer trainer(model, table,
                     {.steps = test::scaled_steps(300), .motion_videos = 16, .arbitrary_videos = 4, .adam = {.lr = 3e-3}, .seed = 2});
  trainer.train(train.motion, train.arbitrary);

  // One stage whose motions are "right" then "down"; the composed video performs them in order.
  TaskKnowledge k;
  k.schema = schema;
  k.instruction = "move the square right then down";
  k.interact_objects = {0};
  ObjectStates env(2);
  env[0] = 0, env[1] = 0;
  k.stages.push_back({"move the square", 0, env, {0, 2}});
  ObjectStates goal(2);
  goal[0] = 1, goal[1] = 1;
  k.goal = goal;

  const RewardModel<GroundTruthStates, ExactMatch, Evaluator> reward(GroundTruthStates{}, ExactMatch{}, Evaluator(model, text));
  auto episode = reward.begin(k);
  std::vector<float> phi;
  std::vector<int> motions;
  for (MotionId m : {0, 2}) {
    const TrainingVideo& v = held_out.motion[std::size_t(m)];
    for (const auto& frame : v.frames) {
      const Observation o{frame, &env, nullptr, nullptr, false};
      const StepInfo info = reward.step(episode, o);
      phi.push_back(info.potential);
      motions.push_back(info.motion);
      CHECK(info.stage == 0);
      CHECK(info.progress >= 0.0f);
      CHECK(info.progress <= 1.0f);
    }
  }
  const auto n = test::SyntheticVideos::length;
  CHECK(std::count(motions.begin(), motions.begin() + n, 0) >= n - 2);
  CHECK(std::count(motions.begin() + n, motions.end(), 1) >= n - 2);
  CHECK(spearman(phi) > 0.8);

  // The batched step gives the same potentials as single steps.
  auto batch = reward.begin_batch(reward.prepare(k), 2);
  std::vector<Observation> obs{{held_out.motion[0].frames[3], &env, nullptr, nullptr, false},
                               {held_out.motion[2].frames[5], &env, nullptr, nullptr, false}};
  std::vector<StepInfo> out(2);
  reward.step(batch, obs, out);
  CHECK(out[0].potential == Approx(phi[3]));
  CHECK(out[1].potential == Approx(phi[std::size_t(n) + 5]));

  // The paper's literal rules plug in too (progress <= 0 under negative L2, DESIGN ambiguity 2).
  const RewardModel<GroundTruthStates, ExactMatch, PaperEvaluator> paper(GroundTruthStates{}, ExactMatch{}, PaperEvaluator(model, text));
  auto e2 = paper.begin(k);
  const StepInfo p = paper.step(e2, obs[0]);
  CHECK(p.progress <= 0.0f);
}
