// The object-state classifier (§4.2, Appendix D.2): learns states from crops, plugs in as a StateEstimator,
// gives unknown_state for a missing box, round-trips through a checkpoint, with a hold margin keeps an
// environment's states through uncertain frames, and tunes that margin per object on labelled videos.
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

// A small classifier trained (seed 1) on the synthetic videos' crops.
StateClassifier<float> trained_classifier(const Schema& schema, const HashTextEncoder& text, const test::SyntheticVideos& train) {
  const auto samples = state_samples(train.motion);
  nn::Rng rng(1);
  StateClassifier<float> model(schema, text, {.crop = 8, .encoder_hidden = {16}, .features = 8, .relevance_hidden = {16}}, rng);
  train_state_classifier(model, std::span<const StateSample>(samples),
                         {.steps = test::scaled_steps(300), .batch = 32, .adam = {.lr = 3e-3}, .seed = 1});
  return model;
}

// A held-out video whose lamp is on and one whose lamp is off.
std::pair<const TrainingVideo*, const TrainingVideo*> lamp_on_and_off(const test::SyntheticVideos& videos) {
  const TrainingVideo* on = nullptr;
  const TrainingVideo* off = nullptr;
  for (const auto& v : videos.motion) (v.states[0][0] ? on : off) = &v;
  REQUIRE(on);
  REQUIRE(off);
  return {on, off};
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
  StateClassifier<float> model = trained_classifier(*schema, text, train);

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

TEST_CASE("ClassifierStates with a hold margin changes a state only on a clear prediction", "[learn][state]") {
  const test::SyntheticVideos train(1, 6, 4), held_out(6, 4, 0);
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  StateClassifier<float> model = trained_classifier(*schema, text, train);

  // Two frames of held-out videos whose lamps differ, both predicted right by the plain classifier.
  const auto [on, off] = lamp_on_and_off(held_out);
  auto observe = [](const TrainingVideo& v) { return Observation{v.frames[0], nullptr, &v.boxes[0], nullptr, false}; };
  const Observation seen[2] = {observe(*on), observe(*off)};
  const ClassifierStates<> plain(model);
  auto pws = plain.make_workspace(*schema, 2);
  ObjectStates p[2];
  plain.estimate(seen, p, pws);
  REQUIRE(p[0][0] == 1);
  REQUIRE(p[1][0] == 0);
  // How sure the classifier is of the lamp being off in the second frame: top relevance minus the other.
  StateClassifier<float>::workspace_type cws;
  const std::vector<StateSample> lamp{{off->frames[0], off->boxes[0].box[0], 0, 0}};
  model.forward(lamp, cws);
  const float margin = model.margin(lamp, 0, cws);
  CHECK(margin == Approx(std::abs(cws.logits(0, 0) - cws.logits(1, 0))));

  // Environment 0 sees the lamp on, then off: a hold margin above the second prediction's keeps "on", one
  // below lets it change; reset forgets the episode.
  for (const float hold : {margin * 2, margin / 2}) {
    const ClassifierStates<> held(model, {}, hold);
    auto ws = held.make_workspace(*schema, 1);
    ObjectStates out;
    held.estimate(std::span(&seen[0], 1), std::span(&out, 1), ws);
    CHECK(out[0] == 1);  // nothing to keep yet: the prediction
    held.estimate(std::span(&seen[1], 1), std::span(&out, 1), ws);
    CHECK(out[0] == (hold > margin ? 1 : 0));
    held.reset(ws, 0);
    held.estimate(std::span(&seen[1], 1), std::span(&out, 1), ws);
    CHECK(out[0] == 0);
  }
}

TEST_CASE("tune_hold_margins picks, per object, the margin ClassifierStates scores best with", "[learn][state]") {
  const test::SyntheticVideos train(1, 6, 4), held_out(6, 4, 0);
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  const StateClassifier<float> model = trained_classifier(*schema, text, train);
  const auto [on, off] = lamp_on_and_off(held_out);
  StateClassifier<float>::workspace_type cws;
  const std::vector<StateSample> lamp{{off->frames[0], off->boxes[0].box[0], 0, 0}};
  model.forward(lamp, cws);
  const float margin = model.margin(lamp, 0, cws);
  REQUIRE(model.predict(lamp, 0, cws) == 0);

  // Two-frame videos: the lamp is seen on, then the off frame. In a "glimpse" the label stays on (a frame that
  // misleads, where holding pays); in a "switch" the lamp really goes off (where holding costs).
  auto two_frames = [&](bool really_off) {
    TrainingVideo v;
    v.frames = {on->frames[0], off->frames[0]};
    v.boxes = {on->boxes[0], off->boxes[0]};
    ObjectStates second = off->states[0];
    if (!really_off) second[0] = on->states[0][0];
    v.states = {on->states[0], second};
    return v;
  };
  const std::vector<float> candidates{margin * 2, margin / 2};
  for (const int glimpses : {3, 1}) {
    std::vector<TrainingVideo> videos(std::size_t(glimpses), two_frames(false));
    videos.push_back(two_frames(true));
    videos.push_back(two_frames(true));
    const std::vector<float> tuned = tune_hold_margins(model, std::span<const TrainingVideo>(videos), candidates);
    REQUIRE(tuned.size() == 2);
    INFO("glimpses: " << glimpses);
    CHECK(tuned[0] == (glimpses > 2 ? margin * 2 : margin / 2));  // 3 glimpses outweigh 2 switches, 1 does not
  }
  CHECK_THROWS_WITH(tune_hold_margins(model, std::span<const TrainingVideo>(), std::span<const float>()),
                    Catch::Contains("no candidate"));
  CHECK_THROWS_WITH(ClassifierStates<>(model, {}, std::vector<float>{1.0f}), Catch::Contains("1 hold margins"));
}
