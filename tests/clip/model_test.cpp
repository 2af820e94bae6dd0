// CLIP forward pass against PyTorch 1.13 (OpenAI clip/model.py semantics, scripts/fixtures_clip_model.py):
// a tiny random-weight model and the full ViT-B/32 shape with formula weights; error = max|a-b| / max|b|.
#include <catch2/catch.hpp>

#include <filesystem>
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

TEST_CASE("the encoder adapters preprocess frames and normalise rows", "[clip][model]") {
  Tiny t;
  const VisionEncoder<> encoder(std::move(t.model.vision));
  static_assert(ImageEncoder<VisionEncoder<>>);
  Image frame(45, 37);  // landscape and odd-sized: resized to height 32, then centre-cropped
  for (std::size_t i = 0; i < frame.pixels.size(); ++i) frame.pixels[i] = std::uint8_t(i * 7 % 251);
  const std::vector<ImageView> batch{frame.view(), frame.view()};
  Matrix out;
  encoder.encode(batch, out);
  REQUIRE(out.rows() == 2);
  REQUIRE(std::size_t(out.cols()) == encoder.dim());
  // The same as preprocessing by hand and calling the tower.
  std::vector<float> pixels(encoder.tower().pixels_per_image());
  Preprocessor{32}(frame.view(), pixels);
  Workspace ws;
  Matrix direct;
  encoder.tower().encode(pixels, 1, direct, ws);
  CHECK(fx::relative_error(out.row(0), direct / direct.norm()) <= 1e-6);
  CHECK(out.row(1).norm() == Approx(1.0f));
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

  // End to end through the real tokenizer: "a photo of a cat" gives the fixture's first id row.
  const std::filesystem::path vocab = std::string(VICTOR_SHARED_DIR) + "/clip/bpe_simple_vocab_16e6.txt.gz";
  if (!std::filesystem::exists(vocab)) {
    WARN("real CLIP vocabulary absent at " << vocab << ": text adapter check skipped");
    return;
  }
  const clip::TextEncoder<> encoder(std::move(model.text), Tokenizer::from_file(vocab));
  Matrix adapted;
  const std::vector<std::string> texts{"a photo of a cat"};
  encoder.encode(texts, adapted);
  const Matrix expected = fx::matrix(j["text_embeddings"], 2).topRows(1);
  CHECK(fx::relative_error(adapted, expected / expected.norm()) <= 1e-5);
}
