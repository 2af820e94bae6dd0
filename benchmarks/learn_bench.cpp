// Learned components: one MPE training step (B = 32 motion + N = 8 arbitrary triplets, 64x64 frames, with the
// first argument's motion context lag: 0 is the paper's single frame, 2 the toy world's default; the second 1
// for the encoder's spatial-softmax keypoints) and
// MPE inference (a batch of the first argument's environments, keypoints as above) / object-state estimation for a
// batch of environments, at the train-reward defaults
// (LearnedRewardSettings: the convolutional encoder and the state classifier of victor-toyworld train-reward).
#include <benchmark/benchmark.h>

#include "learned_reward.hpp"

namespace {

using namespace victor;
using Model = toyworld::LearnedMpe;
const toyworld::LearnedRewardSettings defaults;

struct Frames {
  std::vector<Image> images;
  std::vector<TrainingVideo> motion, arbitrary;
  explicit Frames(int videos) {
    nn::Rng rng(1);
    images.reserve(std::size_t(videos) * 12);
    for (int v = 0; v < videos; ++v) {
      TrainingVideo t;
      t.motion = v % 15;
      for (int f = 0; f < 12; ++f) {
        images.emplace_back(64, 64);
        for (auto& p : images.back().pixels) p = std::uint8_t(rng.index(256));
        t.frames.push_back(images.back().view());
        ObjectStates s(4);
        for (int c = 0; c < 4; ++c) s[c] = 0;
        t.states.push_back(s);
        ObjectBoxes b;
        b.count = 4;
        for (int c = 0; c < 4; ++c) b.box[c] = {float(4 * c), 10, float(4 * c + 20), 30}, b.present[c] = true;
        t.boxes.push_back(b);
      }
      (v % 5 == 4 ? arbitrary : motion).push_back(std::move(t));
    }
  }
};

Model default_model(std::size_t text_dim, int context_lag = defaults.heads.context_lag, bool keypoints = false) {
  nn::Rng rng(0);
  MpeHeadConfig heads = defaults.heads;
  heads.context_lag = context_lag;
  ConvEncoderConfig encoder = defaults.encoder;
  encoder.keypoints = keypoints;
  return Model(ConvEncoder<float>(encoder, rng), text_dim, heads, rng);
}

void BM_learn_mpe_train_step(benchmark::State& state) {
  const Frames data(40);
  const HashTextEncoder text;
  Matrix table(16, Eigen::Index(text.dim()));
  table.setRandom();
  Model model = default_model(text.dim(), int(state.range(0)), state.range(1) == 1);
  auto config = defaults.mpe;
  config.steps = 1 << 30;
  MpeTrainer trainer(model, table, config);
  for (auto _ : state) benchmark::DoNotOptimize(trainer.step(data.motion, data.arbitrary).total);
  state.SetItemsProcessed(state.iterations() * 120);  // triplet frames per step (the context frames are not counted)
}
BENCHMARK(BM_learn_mpe_train_step)->Args({0, 0})->Args({2, 0})->Args({2, 1})->Unit(benchmark::kMillisecond);

void BM_learn_mpe_evaluate(benchmark::State& state) {
  const Frames data(8);
  const HashTextEncoder text;
  const MotionProgressEvaluator<Model, HashTextEncoder> evaluator(
      default_model(text.dim(), defaults.heads.context_lag, state.range(1) == 1), text);
  auto schema = std::make_shared<Schema>();
  schema->motions = {"reach the blue block", "lift the grasped blue block"};
  TaskKnowledge k;
  k.schema = schema;
  k.stages.push_back({"pick", 0, ObjectStates(1), {0, 1}});
  const auto cache = evaluator.prepare(k);
  const auto n = std::size_t(state.range(0));
  auto ws = evaluator.make_workspace(cache, n);
  std::vector<Observation> obs(n);
  for (std::size_t i = 0; i < n; ++i) obs[i].frame = data.images[i % data.images.size()].view();
  std::vector<StageIndex> stages(n, 0);
  std::vector<MotionEstimate> out(n);
  for (auto _ : state) {
    evaluator.evaluate(cache, obs, stages, out, ws);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(n));
}
BENCHMARK(BM_learn_mpe_evaluate)->Args({1, 0})->Args({64, 0})->Args({64, 1})->Unit(benchmark::kMicrosecond);

void BM_learn_classifier_states(benchmark::State& state) {
  const Frames data(8);
  auto schema = std::make_shared<Schema>();
  for (const char* o : {"drawer", "box", "light", "blue_block"}) schema->objects.push_back({o, {"closed", "open"}, {}, 0});
  nn::Rng rng(0);
  const ClassifierStates<> states(StateClassifier<float>(*schema, HashTextEncoder{}, defaults.states, rng), {},
                                  defaults.state_hold_margin);
  const auto n = std::size_t(state.range(0));
  auto ws = states.make_workspace(*schema, n);
  std::vector<Observation> obs(n);
  for (std::size_t i = 0; i < n; ++i) obs[i].frame = data.images[i].view(), obs[i].boxes = &data.motion[0].boxes[0];
  std::vector<ObjectStates> out(n);
  for (auto _ : state) {
    states.estimate(obs, out, ws);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(n));
}
BENCHMARK(BM_learn_classifier_states)->Arg(1)->Arg(64)->Unit(benchmark::kMicrosecond);

}  // namespace
