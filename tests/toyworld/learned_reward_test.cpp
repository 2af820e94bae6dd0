// The toy world's learned reward checkpoint (train-reward's output): its per-object hold margins and its lambda_m
// round-trip and bad ones are refused by name.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "learned_reward.hpp"

using namespace victor;
namespace tw = victor::toyworld;

namespace {

std::filesystem::path scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("victor-learned-reward-" + std::to_string(::getpid()) + "-" + name);
}

tw::LearnedReward untrained(const Schema& schema) {
  const tw::LearnedRewardSettings s;
  nn::Rng rng(3);
  return {s.text, tw::LearnedMpe(ConvEncoder<float>(s.encoder, rng), s.text.dim(), s.heads, rng),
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
