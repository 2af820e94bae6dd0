// The object-state classifier (§4.2, Appendix D.2): learns states from crops, plugs in as a StateEstimator,
// gives unknown_state for a missing box, and round-trips through a checkpoint.
#include <catch2/catch.hpp>

#include "learn_config.hpp"
#include "synthetic_videos.hpp"
#include "victor/concepts.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/motion/checkpoint.hpp"
#include "victor/stage/classifier_states.hpp"

using namespace victor;

static_assert(StateEstimator<ClassifierStates<>>);
static_assert(Detector<GroundTruthDetector>);
static_assert(!Detector<int>);

namespace {

double accuracy(const StateClassifier<float>& model, std::span<const StateSample> samples) {
  StateClassifier<float>::workspace_type ws;
  model.forward(samples, ws);
  int right = 0;
  for (std::size_t s = 0; s < samples.size(); ++s) right += model.predict(samples, s, ws) == samples[s].state;
  return double(right) / double(samples.size());
}

}  // namespace

TEST_CASE("the state classifier learns object states from crops with BCE", "[learn][state]") {
  const test::SyntheticVideos train(1, 6, 4), held_out(2, 2, 2);
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  const auto samples = state_samples(train.motion);
  const auto test_samples = state_samples(held_out.motion);
  REQUIRE(samples.size() == 6 * 4 * 10 * 2);
  double acc = 0;
  for (std::uint64_t attempt = 0; attempt < 3 && acc < 0.99; ++attempt) {  // bounded retries
    nn::Rng rng(attempt);
    StateClassifier<float> model(*schema, text, {.crop = 8, .encoder_hidden = {16}, .features = 8, .relevance_hidden = {16}}, rng);
    const double before = accuracy(model, test_samples);
    train_state_classifier(model, std::span<const StateSample>(samples),
                           {.steps = test::scaled_steps(300), .batch = 32, .adam = {.lr = 3e-3}, .seed = attempt});
    acc = accuracy(model, test_samples);
    CHECK(acc >= before);
  }
  CHECK(acc >= 0.99);
}

TEST_CASE("ClassifierStates estimates every object's state, unknown where a box is missing", "[learn][state]") {
  const test::SyntheticVideos train(1, 6, 4), held_out(5, 1, 0);
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  const auto samples = state_samples(train.motion);
  nn::Rng rng(1);
  StateClassifier<float> model(*schema, text, {.crop = 8, .encoder_hidden = {16}, .features = 8, .relevance_hidden = {16}}, rng);
  train_state_classifier(model, std::span<const StateSample>(samples),
                         {.steps = test::scaled_steps(300), .batch = 32, .adam = {.lr = 3e-3}, .seed = 1});

  safetensors::Writer w;
  write_state_classifier(w, model, "state.");
  const auto file = safetensors::from_bytes(w.to_bytes(), "classifier");
  const ClassifierStates<> states(read_state_classifier(file, "state.", *schema, text));
  auto ws = states.make_workspace(*schema, 4);

  const TrainingVideo& v = held_out.motion.front();
  std::vector<ObjectBoxes> boxes(v.boxes.begin(), v.boxes.begin() + 4);
  boxes[1].present[0] = false;  // the lamp was not detected in frame 1
  std::vector<Observation> obs(4);
  for (std::size_t i = 0; i < 4; ++i) obs[i] = {v.frames[i], nullptr, &boxes[i], nullptr, false};
  obs[3].boxes = nullptr;  // no detector output at all
  std::vector<ObjectStates> out(4);
  states.estimate(obs, out, ws);
  CHECK(out[0] == v.states[0]);
  CHECK(out[1][0] == unknown_state);
  CHECK(out[1][1] == v.states[1][1]);
  CHECK(out[2] == v.states[2]);
  CHECK_FALSE(out[3].known(0));
  CHECK_FALSE(out[3].known(1));

  Schema other = *schema;
  other.objects.pop_back();
  CHECK_THROWS_WITH(states.make_workspace(other, 1), Catch::Contains("trained for 2"));
}
