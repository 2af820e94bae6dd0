// CLIP checkpoint loading: both namings give the same model, the architecture comes from the shapes
// (ViT-B/16- and L/14-like layouts too), and broken checkpoints fail with errors naming the tensor.
#include <catch2/catch.hpp>

#include <fstream>
#include <random>

#include "model_fixtures.hpp"
#include "victor/encoders/clip/loader.hpp"
#include "victor/encoders/clip/synthetic.hpp"

using namespace victor;
using namespace victor::clip;
namespace fx = clip_fixtures;

namespace {

const LoadOptions tiny_heads{3, 2};

std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The tiny OpenAI checkpoint rewritten with `edit` applied to its tensors.
template <class Edit>
safetensors::File edited(const Edit& edit) {
  const auto src = safetensors::open(fx::path("tiny_openai.safetensors"));
  safetensors::Writer w;
  for (const auto& name : src.names()) {
    const Matrix m = src.read(name);
    auto shape = src.info(name).shape;
    edit(name, m, shape, w);
  }
  return safetensors::from_bytes(w.to_bytes(), "edited");
}

Weights<> load(const safetensors::File& f, const LoadOptions& o = tiny_heads) {
  return load_weights(SafetensorsSource(f), o);
}

void check_same(const Weights<>& a, const Weights<>& b) {
  const auto x = to_safetensors(a, Naming::openai).to_bytes();
  const auto y = to_safetensors(b, Naming::openai).to_bytes();
  CHECK(x == y);
}

}  // namespace

TEST_CASE("HuggingFace and OpenAI namings load the same tiny model", "[clip][loader]") {
  const Weights<> openai = load_weights(fx::path("tiny_openai.safetensors"), tiny_heads);
  const Weights<> hf = load_weights(fx::path("tiny_hf.safetensors"), tiny_heads);  // has position_ids (I64), ignored
  check_same(openai, hf);
  const VisionConfig& v = openai.vision.config;
  CHECK(v.width == 48);
  CHECK(v.layers == 2);
  CHECK(v.heads == 3);
  CHECK(v.patch == 8);
  CHECK(v.image == 32);
  CHECK(v.embed == 24);
  const TextConfig& t = hf.text.config;
  CHECK(t.width == 32);
  CHECK(t.layers == 3);
  CHECK(t.heads == 2);
  CHECK(t.context == 77);
  CHECK(t.vocab == 300);
  CHECK(t.embed == 24);
  // The transposed OpenAI projection lands in [out, in] layout.
  const Matrix proj = safetensors::open(fx::path("tiny_openai.safetensors")).read("visual.proj");
  CHECK(openai.vision.projection.weight == proj.transpose());
  CHECK(openai.logit_scale == Approx(std::log(1 / 0.07)));
}

TEST_CASE("the architecture is read from the shapes, B/16- and L/14-like layouts included", "[clip][loader]") {
  for (const auto& [patch, image, width, layers] : {std::tuple{16, 64, 128, 2}, std::tuple{14, 56, 192, 3}}) {
    Config c;
    c.vision = {width, layers, width / 64, patch, image, 32};
    c.text = {64, 2, 1, 16, 50, 32};
    const Weights<> w = synthetic_weights(c);
    for (const Naming n : {Naming::openai, Naming::huggingface}) {
      const auto file = safetensors::from_bytes(to_safetensors(w, n).to_bytes(), "converted");
      const Weights<> back = load(file, {});  // heads from width / 64, as CLIP infers them
      CHECK(back.vision.config.patch == patch);
      CHECK(back.vision.config.image == image);
      CHECK(back.vision.config.heads == width / 64);
      CHECK(back.vision.config.layers == layers);
      CHECK(back.text.config.context == 16);
      check_same(back, w);
    }
  }
}

TEST_CASE("a half-precision checkpoint loads into fp32", "[clip][loader]") {
  const auto f16 = edited([](const std::string& name, const Matrix& m, const Shape& shape, safetensors::Writer& w) {
    w.add(name, std::span<const float>(m.data(), std::size_t(m.size())), shape, safetensors::Dtype::F16);
  });
  const Weights<> half = load(f16);
  const Weights<> full = load_weights(fx::path("tiny_openai.safetensors"), tiny_heads);
  CHECK((half.text.token_embedding - full.text.token_embedding).cwiseAbs().maxCoeff() <= 1e-3f);
  CHECK(half.text.token_embedding != full.text.token_embedding);
}

TEST_CASE("broken checkpoints fail with the tensor's name and expected shape", "[clip][loader]") {
  SECTION("missing tensor") {
    const auto f = edited([](const std::string& name, const Matrix& m, const Shape& shape, safetensors::Writer& w) {
      if (name != "transformer.resblocks.1.mlp.c_fc.bias") w.add(name, std::span(m.data(), std::size_t(m.size())), shape);
    });
    CHECK_THROWS_MATCHES(load(f), format_error,
                         Catch::Matchers::Message("clip checkpoint 'edited': missing tensor "
                                                  "'transformer.resblocks.1.mlp.c_fc.bias' of shape [128]"));
  }
  SECTION("misshaped tensor") {
    const auto f = edited([](const std::string& name, const Matrix& m, const Shape& shape, safetensors::Writer& w) {
      const Shape s = name == "visual.transformer.resblocks.0.attn.out_proj.weight" ? Shape{24, 96} : shape;
      w.add(name, std::span(m.data(), std::size_t(m.size())), s);
    });
    CHECK_THROWS_WITH(load(f), Catch::Contains("'visual.transformer.resblocks.0.attn.out_proj.weight' has shape [24, 96], "
                                               "expected [48, 48]"));
  }
  SECTION("no transformer blocks, or not CLIP at all") {
    const auto f = edited([](const std::string& name, const Matrix& m, const Shape& shape, safetensors::Writer& w) {
      if (name.find("visual.transformer") == std::string::npos) w.add(name, std::span(m.data(), std::size_t(m.size())), shape);
    });
    CHECK_THROWS_WITH(load(f), Catch::Contains("no transformer blocks"));
    safetensors::Writer other;
    const float x[2] = {1, 2};
    other.add("weight", x, {2});
    CHECK_THROWS_WITH(load(safetensors::from_bytes(other.to_bytes())), Catch::Contains("not a CLIP checkpoint"));
  }
  SECTION("head count not derivable from the width") {
    CHECK_THROWS_WITH(load_weights(fx::path("tiny_openai.safetensors")), Catch::Contains("not a multiple of 64"));
  }
  SECTION("truncated, garbage and huge-header files") {
    auto bytes = file_bytes(fx::path("tiny_openai.safetensors"));
    REQUIRE(bytes.size() > 1000);
    for (const std::size_t keep : {std::size_t(0), std::size_t(7), std::size_t(100), bytes.size() - 1}) {
      const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(keep));
      CHECK_THROWS_AS(load(safetensors::from_bytes(cut, "cut")), format_error);
    }
    std::mt19937 rng(5);
    std::vector<std::uint8_t> garbage(4096);
    for (auto& b : garbage) b = std::uint8_t(rng());
    CHECK_THROWS_AS(load(safetensors::from_bytes(garbage, "garbage")), victor::error);
    std::vector<std::uint8_t> huge(16, 0);
    huge[6] = 0xFF;  // a header size of ~2^55 bytes
    CHECK_THROWS_AS(load(safetensors::from_bytes(huge, "huge")), format_error);
    CHECK_THROWS_AS(load_weights(std::string(VICTOR_FIXTURES_DIR) + "/clip/model/absent.safetensors"), io_error);
  }
}
