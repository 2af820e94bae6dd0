// The toy world's learned reward checkpoint (train-reward's output): its per-object hold margins, its lambda_m and
// its progress range round-trip and bad ones are refused by name.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "learned_reward.hpp"
#include "support/checkpoint_metadata.hpp"

using namespace victor;
namespace tw = victor::toyworld;

namespace {

std::filesystem::path scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("victor-learned-reward-" + std::to_string(::getpid()) + "-" + name);
}

tw::LearnedReward untrained(const Schema& schema) {
  const tw::LearnedRewardSettings s;
  nn::Rng rng(3);
  return {{s.text, tw::LearnedMpe(ConvEncoder<float>(s.encoder, rng), s.text.dim(), s.heads, rng)},
          StateClassifier<float>(schema, s.text, s.states, rng), std::vector<float>(schema.objects.size(), 1.5f)};
}

}  // namespace

TEST_CASE("a learned reward checkpoint keeps its hold margins and refuses bad ones", "[toyworld][learned]") {
  const auto schema = schemas::paper_sim();
  tw::LearnedReward model = untrained(*schema);
  const std::size_t objects = schema->objects.size();
  REQUIRE(objects >= 2);
  const auto path = scratch("model.safetensors");
  model.hold_margins.assign(objects, 0.5f);
  model.hold_margins[1] = 8.0f;
  model.save(path);
  const tw::LearnedReward back = tw::LearnedReward::load(path, *schema);
  CHECK(back.hold_margins == model.hold_margins);
  CHECK(back.reward_model().state_estimator().hold_margins() == model.hold_margins);

  for (const std::vector<float>& bad : {std::vector<float>(objects, -1.0f), std::vector<float>(objects, NAN),
                                        std::vector<float>(objects - 1, 1.0f)}) {
    model.hold_margins = bad;
    model.save(path);
    CHECK_THROWS_WITH(tw::LearnedReward::load(path, *schema), Catch::Contains("state_hold_margins") && Catch::Contains(path.string()));
  }
  std::filesystem::remove(path);
}

TEST_CASE("a learned reward checkpoint keeps its lambda_m and refuses a bad one", "[toyworld][learned]") {
  const auto schema = schemas::paper_sim();
  tw::LearnedReward model = untrained(*schema);
  const auto path = scratch("lambda.safetensors");
  model.lambda_m = 12.5f;
  model.save(path);
  const tw::LearnedReward back = tw::LearnedReward::load(path, *schema);
  CHECK(back.lambda_m == 12.5f);
  CHECK(back.reward_model().evaluator().progress().lambda_m == 12.5f);
  for (float bad : {0.0f, -3.0f, float(NAN), float(INFINITY)}) {  // NaN and inf are written as JSON null
    INFO(bad);
    model.lambda_m = bad;
    model.save(path);
    CHECK_THROWS_WITH(tw::LearnedReward::load(path, *schema),
                      Catch::Contains("'lambda_m'") && Catch::Contains("finite number > 0") && Catch::Contains(path.string()));
  }
  std::filesystem::remove(path);
}

TEST_CASE("a learned reward checkpoint keeps its progress range and refuses a bad one", "[toyworld][learned]") {
  const auto schema = schemas::paper_sim();
  const std::size_t motions = schema->motions.size();
  REQUIRE(motions >= 3);
  tw::LearnedReward model = untrained(*schema);
  const auto path = scratch("range.safetensors");
  model.save(path);  // without a range, as checkpoints older than it
  CHECK_FALSE(tw::LearnedReward::load(path, *schema).progress_range);
  CHECK_THROWS_WITH(tw::LearnedReward::load(path, *schema).calibrated_progress(), Catch::Contains("no progress range"));

  ProgressRange range{std::vector<double>(motions, 20.0), std::vector<double>(motions, 5.0), std::vector<int>(motions, 4)};
  range.start[1] = 30.0;
  range.videos[2] = 0;  // a motion without videos: NaN distances, written as null
  range.start[2] = range.end[2] = std::nan("");
  model.progress_range = range;
  model.save(path);
  const tw::LearnedReward back = tw::LearnedReward::load(path, *schema);
  REQUIRE(back.progress_range);
  CHECK(back.progress_range->start[1] == 30.0);
  CHECK(back.progress_range->end[0] == 5.0);
  CHECK(back.progress_range->videos == range.videos);
  CHECK(std::isnan(back.progress_range->start[2]));
  // The calibrated reading a motion with videos gets: 0 at its start distance, `at_end` at its end.
  range.videos[2] = 4;
  range.start[2] = 20.0, range.end[2] = 5.0;
  model.progress_range = range;
  model.save(path);
  const CalibratedProgress calibrated = tw::LearnedReward::load(path, *schema).calibrated_progress(0.8f);
  CHECK(calibrated(-30.0f, 1) == Approx(0.0f));
  CHECK(calibrated(-5.0f, 1) == Approx(0.8f));

  auto refused = [&](ProgressRange bad, const char* what) {
    INFO(what);
    model.progress_range = std::move(bad);
    model.save(path);
    CHECK_THROWS_WITH(tw::LearnedReward::load(path, *schema),
                      Catch::Contains("'progress_range'") && Catch::Contains(what) && Catch::Contains(path.string()));
  };
  ProgressRange shorter = range;
  shorter.end.pop_back();
  refused(shorter, "one per motion");
  ProgressRange negative = range;
  negative.end[0] = -1;
  refused(negative, "motion 0: distance '-1.0', expected a finite number >= 0");
  ProgressRange unmeasured = range;
  unmeasured.start[3] = std::nan("");  // null although the motion has videos
  refused(unmeasured, "motion 3: distance 'null'");
  ProgressRange orphan = range;
  orphan.videos[1] = 0;  // distances although no video was measured
  refused(orphan, "motion 1: distance '30.0' without videos");
  ProgressRange uncounted = range;
  uncounted.videos[0] = -2;
  refused(uncounted, "motion 0: video count '-2'");
  ProgressRange countless = range;
  countless.videos[2] = 2000000000;  // fits an int, but no training set is that large
  refused(countless, "motion 2: video count '2000000000', expected an integer in [0, 1000000000]");
  std::filesystem::remove(path);
}

TEST_CASE("a learned reward checkpoint whose metadata is not JSON is refused by key", "[toyworld][learned]") {
  const auto schema = schemas::paper_sim();
  const auto path = scratch("garbage.safetensors");
  for (const char* key : {"progress_range", "lambda_m", "state_hold_margins"}) {
    for (const char* garbage : {"{\"start\": [1, 2", "not json", "", "[[[[[[[["}) {
      INFO(key << " = '" << garbage << "'");
      untrained(*schema).save(path);
      test::set_metadata(path, key, garbage);
      CHECK_THROWS_WITH(tw::LearnedReward::load(path, *schema),
                        Catch::Contains(std::string("'") + key + "'") && Catch::Contains(path.string()));
    }
  }
  std::filesystem::remove(path);
}

// The MPE alone (experiment's victor_mpe.safetensors): its parameters, lambda_m, range and provenance round-trip;
// each loader refuses the other's file by its format, and a provenance that is not a JSON object is refused.
TEST_CASE("an MPE checkpoint keeps the MPE and its reading and is told apart from a learned reward",
          "[toyworld][learned]") {
  const auto schema = schemas::paper_sim();
  const std::size_t motions = schema->motions.size();
  tw::LearnedReward whole = untrained(*schema);
  tw::MpeCheckpoint alone = whole;  // the MPE half of a learned reward
  alone.lambda_m = 9.5f;
  alone.progress_range = ProgressRange{std::vector<double>(motions, 20.0), std::vector<double>(motions, 5.0),
                                       std::vector<int>(motions, 4)};
  const auto path = scratch("mpe.safetensors");
  alone.save_mpe(path, {{"command", "victor-toyworld experiment --seed 2"}, {"concordance", 0.75}});
  const tw::MpeCheckpoint back = tw::MpeCheckpoint::load(path, *schema);
  CHECK(back.lambda_m == 9.5f);
  REQUIRE(back.progress_range);
  CHECK(back.progress_range->start == alone.progress_range->start);
  CHECK(back.motion_names == schema->motions);
  const auto f = safetensors::open(path);
  CHECK(tw::checkpoint_format(f) == "victor-mpe");
  CHECK_FALSE(f.contains("state.config"));
  const auto provenance = tw::read_provenance(f, path);
  CHECK(provenance["command"] == "victor-toyworld experiment --seed 2");
  CHECK(provenance["concordance"] == 0.75);

  // The same MPE: its embeddings of a frame (and of its context frame) are those of the model saved.
  Image frame(64, 64, 3);
  for (std::size_t i = 0; i < frame.pixels.size(); ++i) frame.pixels[i] = std::uint8_t(i * 7 % 251);
  const std::vector<ImageView> frames{frame.view()};
  nn::Mat<float> f0, m0, p0, f1, m1, p1;
  tw::LearnedMpe::tape_type tape;
  alone.mpe.forward(frames, frames, f0, m0, p0, tape);
  back.mpe.forward(frames, frames, f1, m1, p1, tape);
  CHECK(m1 == m0);
  CHECK(p1 == p0);

  CHECK_THROWS_WITH(tw::LearnedReward::load(path, *schema),
                    Catch::Contains("not a victor learned reward model") && Catch::Contains("\"victor-mpe\"") &&
                        Catch::Contains(path.string()));
  const auto learned = scratch("learned.safetensors");
  whole.save(learned);
  CHECK_THROWS_WITH(tw::MpeCheckpoint::load(learned, *schema),
                    Catch::Contains("not a victor MPE") && Catch::Contains("\"victor-learned-reward\""));
  for (const char* garbage : {"[1, 2]", "not json", "\"a string\""}) {
    INFO(garbage);
    test::set_metadata(path, "provenance", garbage);
    CHECK_THROWS_WITH(tw::read_provenance(safetensors::open(path), path),
                      Catch::Contains("'provenance'") && Catch::Contains("expected a JSON object"));
  }
  std::filesystem::remove(path);
  std::filesystem::remove(learned);
}
