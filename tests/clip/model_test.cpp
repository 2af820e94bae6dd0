// CLIP forward pass against PyTorch 1.13 (OpenAI clip/model.py semantics, scripts/fixtures_clip_model.py):
// a tiny random-weight model and the full ViT-B/32 shape with formula weights; error = max|a-b| / max|b|.
#include <catch2/catch.hpp>

#include <span>

#include "model_fixtures.hpp"
#include "victor/encoders/clip/loader.hpp"
#include "victor/encoders/clip/model.hpp"
#include "victor/encoders/clip/synthetic.hpp"

using namespace victor;
using namespace victor::clip;
namespace fx = clip_fixtures;

namespace {

const LoadOptions tiny_heads{3, 2};  // the tiny model's widths are not multiples of 64

struct Tiny {
  nlohmann::json j = fx::read_json("tiny.json");
  Model<> model{load_weights(fx::path("tiny_openai.safetensors"), tiny_heads)};
  std::vector<float> pixels = fx::floats(j["pixels"]);
  std::vector<std::int32_t> ids = fx::ids(j["ids"]);
  Matrix image_ref = fx::matrix(j["image_embeddings"], 2);
  Matrix text_ref = fx::matrix(j["text_embeddings"], 3);
};

}  // namespace

TEST_CASE("tiny model matches PyTorch for images and texts", "[clip][model]") {
  Tiny t;
  Workspace ws;
  Matrix image, text;
  t.model.vision.encode(t.pixels, 2, image, ws);
  t.model.text.encode(t.ids, 3, text, ws);
  CHECK(fx::relative_error(image, t.image_ref) <= 1e-5);
  CHECK(fx::relative_error(text, t.text_ref) <= 1e-5);  // includes a text whose end token is at position 76

  Matrix logits;
  t.model.logits(image, text, logits);
  CHECK(fx::relative_error(logits, fx::matrix(t.j["logits"], 2)) <= 1e-5);
}

TEST_CASE("batch items and thread counts do not change an embedding", "[clip][model]") {
  Tiny t;
  Workspace ws;
  Matrix all, one;
  t.model.vision.encode(t.pixels, 2, all, ws);
  const std::size_t per = t.model.vision.pixels_per_image();
  t.model.vision.encode(std::span(t.pixels).subspan(per, per), 1, one, ws);
  CHECK(fx::relative_error(one, all.bottomRows(1)) <= 1e-6);

  Model<> single(load_weights(fx::path("tiny_openai.safetensors"), tiny_heads), EigenGemm(1));
  Matrix text1, text2;
  single.text.encode(t.ids, 3, text1, ws);
  t.model.text.encode(t.ids, 3, text2, ws);
  CHECK(fx::relative_error(text1, text2) <= 1e-6);
  // The second text alone (end token at position 1) runs on 2 tokens instead of the batch's 77.
  Matrix short_text;
  t.model.text.encode(std::span(t.ids).subspan(77, 77), 1, short_text, ws);
  CHECK(fx::relative_error(short_text, text2.middleRows(1, 1)) <= 1e-6);
}

TEST_CASE("towers reject inputs of the wrong size or out of the vocabulary", "[clip][model]") {
  Tiny t;
  Workspace ws;
  Matrix out;
  CHECK_THROWS_AS(t.model.vision.encode(std::span(t.pixels).first(100), 1, out, ws), shape_error);
  std::vector<std::int32_t> bad(77, 0);
  bad[3] = 300;
  CHECK_THROWS_WITH(t.model.text.encode(bad, 1, out, ws), Catch::Contains("outside the vocabulary"));
  bad[3] = -1;
  CHECK_THROWS_AS(t.model.text.encode(bad, 1, out, ws), shape_error);
  CHECK_THROWS_AS(t.model.text.encode(std::span(bad).first(76), 1, out, ws), shape_error);
}

TEST_CASE("full ViT-B/32 shape with formula weights matches PyTorch", "[clip][model][vit_b32]") {
  const auto j = fx::read_json("vit_b32_synthetic.json");
  const Config c = fx::config(j["config"]);
  Weights<> w = synthetic_weights(c);
  // The formula itself agrees with the script's numpy version, bit for bit.
  CHECK(fx::floats(j["probe"]["visual.conv1.weight"]) ==
        std::vector<float>(w.vision.patch_embedding.weight.data(), w.vision.patch_embedding.weight.data() + 4));
  const std::vector<float> proj_probe = fx::floats(j["probe"]["visual.proj"]);  // stored [width, embed]
  for (int i = 0; i < 4; ++i) CHECK(proj_probe[std::size_t(i)] == w.vision.projection.weight(i, 0));
  CHECK(fx::floats(j["probe"]["ln_final.weight"]) ==
        std::vector<float>(w.text.ln_final.weight.data(), w.text.ln_final.weight.data() + 4));

  Model<> model(std::move(w));
  const std::vector<float> pixels = fx::synthetic_pixels(model.vision.pixels_per_image());
  CHECK(fx::floats(j["probe"]["pixels"]) == std::vector<float>(pixels.begin(), pixels.begin() + 4));
  Workspace ws;
  Matrix image, text;
  model.vision.encode(pixels, 1, image, ws);
  model.text.encode(fx::ids(j["ids"]), 2, text, ws);
  const double image_error = fx::relative_error(image, fx::matrix(j["image_embeddings"], 1));
  const double text_error = fx::relative_error(text, fx::matrix(j["text_embeddings"], 2));
  INFO("image rel err " << image_error << ", text rel err " << text_error);
  CHECK(image_error <= 1e-5);
  CHECK(text_error <= 1e-5);
}
