// The learned MPE inside the lead's RewardModel in place of the oracle (§4.3 inference, §4.4 potential):
// it satisfies MotionEvaluator, follows the motions of a composed video, and phi rises with time.
#include <algorithm>
#include <limits>
#include <numeric>
#include <utility>

#include <catch2/catch.hpp>

#include "learn_config.hpp"
#include "synthetic_videos.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/motion/evaluator.hpp"
#include "victor/motion/lambda_m.hpp"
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

// One stage whose motions are "right" then "down" (synthetic motions 0 and 2), in the object states `env`.
TaskKnowledge right_then_down(const ObjectStates& env) {
  TaskKnowledge k;
  k.schema = test::synthetic_schema();
  k.instruction = "move the square right then down";
  k.stages.push_back({"move the square", 0, env, {0, 2}});
  return k;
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

  // Each motion read on its own range (CalibratedProgress, given the schema's MotionId of motion*): 0 about
  // where the motion's videos begin and 1 about where they end.
  using Calibrated = MotionProgressEvaluator<Model, HashTextEncoder, NegativeL2, WellPosedConfidence, CalibratedProgress>;
  const CalibratedProgress rule(measure_progress_range(model, table, train.motion));
  const RewardModel<GroundTruthStates, ExactMatch, Calibrated> calibrated(
      GroundTruthStates{}, ExactMatch{}, Calibrated(model, text, {}, {}, rule));
  for (MotionId m : {0, 2}) {
    const TrainingVideo& v = held_out.motion[std::size_t(m)];
    auto e3 = calibrated.begin(k);
    const StepInfo first = calibrated.step(e3, {v.frames.front(), &env, nullptr, nullptr, false});
    for (std::size_t t = 1; t + 1 < v.frames.size(); ++t) calibrated.step(e3, {v.frames[t], &env, nullptr, nullptr, false});
    const StepInfo last = calibrated.step(e3, {v.frames.back(), &env, nullptr, nullptr, false});
    CHECK(first.progress < 0.3f);
    CHECK(last.progress > 0.7f);
  }
}

TEST_CASE("a motion-aware progress rule gets the schema's MotionId of motion*, not its place in the stage",
          "[learn][reward]") {
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  nn::Rng rng(5);
  const Model model(PixelEncoder<float>({.input = 16, .hidden = {8}, .dim = 8}, rng), text.dim(), {.hidden = {}}, rng);
  struct Spy {
    std::vector<MotionId>* seen;
    float operator()(float, MotionId b) const { return seen->push_back(b), 0.25f; }
  };
  static_assert(MotionAwareProgress<Spy> && MotionAwareProgress<CalibratedProgress>);
  static_assert(!MotionAwareProgress<WellPosedProgress>);
  std::vector<MotionId> seen;
  using SpyEvaluator = MotionProgressEvaluator<Model, HashTextEncoder, NegativeL2, WellPosedConfidence, Spy>;
  const SpyEvaluator evaluator(model, text, {}, {}, Spy{&seen}, -1e9f);  // accepts every frame
  ObjectStates env(2);
  TaskKnowledge k = right_then_down(env);
  k.stages[0].motions = {2, 0};  // no candidate's place in the stage is its MotionId
  const auto task = evaluator.prepare(k);
  auto ws = evaluator.make_workspace(task, 1);
  const test::SyntheticVideos videos(3, 1, 0);
  std::vector<Observation> obs;
  std::vector<StageIndex> stages;
  for (const auto& v : videos.motion)
    for (const auto& frame : v.frames) obs.push_back({frame, &env, nullptr, nullptr, false}), stages.push_back(0);
  std::vector<MotionEstimate> out(obs.size());
  evaluator.evaluate(task, obs, stages, out, ws);
  REQUIRE(seen.size() == obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    CHECK(seen[i] == k.stages[0].motions[std::size_t(out[i].motion)]);
    CHECK(out[i].progress == 0.25f);
  }
}

TEST_CASE("with a motion context the evaluator gives each environment the embedding of its frame lag steps back",
          "[learn][reward]") {
  const test::SyntheticVideos videos(3, 1, 0);
  const HashTextEncoder text{.width = 16};
  nn::Rng rng(5);
  const Model model(PixelEncoder<float>({.input = 16, .hidden = {}, .dim = 12}, rng), text.dim(), {.hidden = {8}, .context_lag = 2}, rng);
  ObjectStates env(2);
  env[0] = 0, env[1] = 0;
  const Evaluator evaluator(model, text);
  const auto task = evaluator.prepare(right_then_down(env));
  auto ws = evaluator.make_workspace(task, 2);
  // Environment 0 plays video 0 throughout; environment 1 plays video 2 and restarts it at frame 5.
  const auto& a = videos.motion[0].frames;
  const auto& b = videos.motion[2].frames;
  const std::vector<StageIndex> stages{0, 0};
  std::vector<MotionEstimate> out(2);
  for (std::size_t t = 0; t < a.size(); ++t) {
    INFO("frame " << t);
    if (t == 5) evaluator.reset(ws, 1);
    const std::size_t u = t < 5 ? t : t - 5;  // environment 1's frame in its episode
    const std::vector<Observation> obs{{a[t], &env, nullptr, nullptr, false}, {b[u], &env, nullptr, nullptr, false}};
    evaluator.evaluate(task, obs, stages, out, ws);
    // The reference: the model on each frame with its context frame, as the trainer pairs them.
    const std::vector<ImageView> frames{a[t], b[u]}, context{a[t >= 2 ? t - 2 : 0], b[u >= 2 ? u - 2 : 0]};
    nn::Mat<float> f, m, p;
    Model::tape_type tape;
    model.forward(frames, context, f, m, p, tape);
    CHECK((ws.m - m).cwiseAbs().maxCoeff() < 1e-5f);
    CHECK((ws.p - p).cwiseAbs().maxCoeff() < 1e-5f);
  }
}

namespace {

// A stand-in for the MPE heads with known embeddings: a frame whose first pixel is v has motion embedding
// m = l_0 + (v / 255) (l_1 - l_0) between the two candidates' texts, and progress embedding p = m.
struct BlendModel {
  using scalar_type = float;
  struct tape_type {};
  nn::Mat<float> text;  // the two candidates' text embeddings
  std::size_t text_dim() const { return std::size_t(text.cols()); }
  void forward(std::span<const ImageView> frames, nn::Mat<float>& f, nn::Mat<float>& m, nn::Mat<float>& p, tape_type&) const {
    m.resize(Eigen::Index(frames.size()), text.cols());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const float a = float(frames[i].data[0]) / 255.0f;
      m.row(Eigen::Index(i)) = text.row(0) + a * (text.row(1) - text.row(0));
    }
    f = m, p = m;
  }
};

// right_then_down in the all-0 object states, over a BlendModel between its candidates' texts (synthetic motions
// 0 and 2), with frames of one value v.
struct BlendTask {
  HashTextEncoder text{.width = 16};
  ObjectStates env = zeros();
  TaskKnowledge k = right_then_down(env);
  BlendModel blend = between_candidates(text);

  static ObjectStates zeros() {
    ObjectStates env(2);
    env[0] = 0, env[1] = 0;
    return env;
  }
  static BlendModel between_candidates(const HashTextEncoder& text) {
    const Matrix candidates = motion_text_table(*test::synthetic_schema(), text);
    BlendModel blend{.text = nn::Mat<float>(2, candidates.cols())};
    blend.text.row(0) = candidates.row(0), blend.text.row(1) = candidates.row(2);
    return blend;
  }
  static Image frame(std::uint8_t v) {
    Image im(4, 4, 3);
    std::fill(im.pixels.begin(), im.pixels.end(), v);
    return im;
  }
};

}  // namespace

TEST_CASE("a filtered evaluator remembers each environment of a batch until the RewardModel resets it",
          "[learn][reward][selection]") {
  const BlendTask task;
  const auto& [text, env, k, blend] = task;
  using Filtered = MotionProgressEvaluator<BlendModel, HashTextEncoder, NegativeL2, WellPosedConfidence, WellPosedProgress,
                                           FilteredSelection>;
  static_assert(MotionEvaluator<Filtered>);
  const RewardModel<GroundTruthStates, ExactMatch, Filtered> reward(GroundTruthStates{}, ExactMatch{},
                                                                    Filtered(blend, text, {}, {}, {}, 0.0f, {.stickiness = 0.95f}));
  // Frames clearly showing candidate 0 (v = 0) and one slightly nearer candidate 1 (v = 140 of 255).
  const Image clear = BlendTask::frame(0), ambiguous = BlendTask::frame(140);
  const Observation seen_clear{clear.view(), &env, nullptr, nullptr, false}, seen_ambiguous{ambiguous.view(), &env, nullptr, nullptr, false};

  // Environment 0 has seen candidate 0 for a while, environment 1 nothing: on the ambiguous frame the first
  // keeps motion 0 and the second, with no memory, picks motion 1.
  auto batch = reward.begin_batch(reward.prepare(k), 2);
  std::vector<StepInfo> out(2);
  const std::vector<Observation> warm{seen_clear, seen_clear}, probe{seen_ambiguous, seen_ambiguous};
  for (int t = 0; t < 4; ++t) reward.step(batch, warm, out);
  reward.reset(batch, 1);
  reward.step(batch, probe, out);
  CHECK(out[0].motion == 0);
  CHECK(out[1].motion == 1);
  // The per-frame rule has no memory: motion 1 for both.
  const RewardModel<GroundTruthStates, ExactMatch, MotionProgressEvaluator<BlendModel, HashTextEncoder>> paper(
      GroundTruthStates{}, ExactMatch{}, MotionProgressEvaluator<BlendModel, HashTextEncoder>(blend, text, {}, {}, {}, 0.0f));
  auto single = paper.begin(k);
  for (int t = 0; t < 4; ++t) paper.step(single, seen_clear);
  CHECK(paper.step(single, seen_ambiguous).motion == 1);
}

namespace {

// A Selection that picks the nearest candidate and writes down what the evaluator reports after each frame.
struct ListeningSelection {
  struct state_type {};
  std::vector<std::pair<float, MotionId>>* heard;
  int operator()(std::span<const float> s, StageIndex, state_type&) const {
    return int(std::max_element(s.begin(), s.end()) - s.begin());
  }
  void progressed(float s, MotionId b, state_type&) const { heard->emplace_back(s, b); }
};

}  // namespace

TEST_CASE("the evaluator tells its Selection S(p, l^b) at motion* b, -infinity where no motion was confident",
          "[learn][reward][selection]") {
  const BlendTask task;
  const auto& [text, env, k, blend] = task;
  const Image on_first = BlendTask::frame(0), near_second = BlendTask::frame(200);  // p = l_0; 200/255 to l_1
  const std::vector<Observation> obs{{on_first.view(), &env, nullptr, nullptr, false},
                                     {near_second.view(), &env, nullptr, nullptr, false}};
  const nn::Mat<float> p_second = blend.text.row(0) + (200.0f / 255.0f) * (blend.text.row(1) - blend.text.row(0));
  const float s_second = float(NegativeL2{}(p_second.row(0), blend.text.row(1)));
  REQUIRE(s_second < 0);
  using Listening = MotionProgressEvaluator<BlendModel, HashTextEncoder, NegativeL2, WellPosedConfidence,
                                            WellPosedProgress, ListeningSelection>;
  for (const float lambda_c : {-1e9f, 1.0f}) {  // every frame confident; none
    INFO("lambda_c " << lambda_c);
    std::vector<std::pair<float, MotionId>> heard;
    const RewardModel<GroundTruthStates, ExactMatch, Listening> reward(
        GroundTruthStates{}, ExactMatch{}, Listening(blend, text, {}, {}, {}, lambda_c, {.heard = &heard}));
    auto batch = reward.begin_batch(reward.prepare(k), 2);
    std::vector<StepInfo> out(2);
    reward.step(batch, obs, out);
    REQUIRE(heard.size() == 2);
    CHECK(heard[0].second == 0);  // the schema's MotionIds of the nearest candidates
    CHECK(heard[1].second == 2);
    if (lambda_c < 0) {
      CHECK(heard[0].first == Approx(0.0f).margin(1e-5));
      CHECK(heard[1].first == Approx(s_second).epsilon(1e-5));
      for (std::size_t i = 0; i < 2; ++i) CHECK(out[i].progress == WellPosedProgress{}(heard[i].first));
    } else {
      for (const auto& [s, b] : heard) CHECK(s == -std::numeric_limits<float>::infinity());
      CHECK(out[1].progress == 0.0f);
    }
  }
}
