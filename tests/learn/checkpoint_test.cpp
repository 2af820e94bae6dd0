// Checkpoints of the learned components: a round trip rebuilds the same model from the file alone; wrong names,
// wrong shapes, bad metadata and truncated or garbage files give clear victor errors.
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "synthetic_videos.hpp"
#include "victor/motion/checkpoint.hpp"

using namespace victor;

namespace {

using Model = MotionProgressModel<PixelEncoder<float>>;

Model make_model(std::uint64_t seed, int hidden = 12) {
  nn::Rng rng(seed);
  return Model(PixelEncoder<float>({.input = 8, .hidden = {hidden}, .dim = 10}, rng), 6, {.hidden = {7}}, rng);
}

std::vector<std::uint8_t> model_bytes(Model& m, const std::string& prefix = "mpe.") {
  safetensors::Writer w;
  write_mpe(w, m, prefix);
  return w.to_bytes();
}

}  // namespace

TEST_CASE("an MPE checkpoint rebuilds the same model, architecture included", "[learn][checkpoint]") {
  Model m = make_model(1);
  const auto path = std::filesystem::temp_directory_path() / "victor_learn_checkpoint_test.safetensors";
  {
    safetensors::Writer w;
    write_mpe(w, m, "mpe.");
    w.save(path);
  }
  const Model back = read_mpe<PixelEncoder<float>>(safetensors::open(path), "mpe.");
  std::filesystem::remove(path);
  CHECK(back.encoder().config().input == 8);
  CHECK(back.encoder().config().hidden == std::vector<int>{12});
  CHECK(back.text_dim() == 6);
  test::SyntheticVideos v(1, 1, 0);
  nn::Mat<float> f1, m1, p1, f2, m2, p2;
  Model::tape_type t1, t2;
  m.forward(v.motion[0].frames, f1, m1, p1, t1);
  back.forward(v.motion[0].frames, f2, m2, p2, t2);
  CHECK(m1 == m2);
  CHECK(p1 == p2);
}

TEST_CASE("an MPE checkpoint keeps the motion context's lag and heads: files from before them read as the single "
          "frame and as both heads",
          "[learn][checkpoint]") {
  nn::Rng rng(2);
  Model m(PixelEncoder<float>({.input = 8, .hidden = {}, .dim = 10}, rng), 6, {.hidden = {7}, .context_lag = 3}, rng);
  const auto f = safetensors::from_bytes(model_bytes(m), "context");
  const Model back = read_mpe<PixelEncoder<float>>(f, "mpe.");
  CHECK(back.context_lag() == 3);
  test::SyntheticVideos v(1, 1, 0);
  const auto& frames = v.motion[0].frames;
  const std::vector<ImageView> context(frames.rbegin(), frames.rend());
  nn::Mat<float> f1, m1, p1, f2, m2, p2;
  Model::tape_type t1, t2;
  m.forward(frames, context, f1, m1, p1, t1);
  back.forward(frames, context, f2, m2, p2, t2);
  CHECK(m1 == m2);
  CHECK(p1 == p2);

  Model motion_only(PixelEncoder<float>({.input = 8, .hidden = {}, .dim = 10}, rng), 6,
                    {.hidden = {7}, .context_lag = 2, .progress_context = false}, rng);
  const Model read = read_mpe<PixelEncoder<float>>(safetensors::from_bytes(model_bytes(motion_only), "motion"), "mpe.");
  CHECK(read.context_lag() == 2);
  CHECK_FALSE(read.progress_sees_context());
  motion_only.forward(frames, context, f1, m1, p1, t1);
  read.forward(frames, context, f2, m2, p2, t2);
  CHECK(m1 == m2);
  CHECK(p1 == p2);

  Model single = make_model(1);
  safetensors::Writer w;
  write_mpe(w, single, "mpe.");
  w.metadata("mpe.heads", R"({"hidden": [7], "activation": "relu"})");  // as written before motion contexts
  CHECK(read_mpe<PixelEncoder<float>>(safetensors::from_bytes(w.to_bytes(), "old"), "mpe.").context_lag() == 0);
  safetensors::Writer before;  // a context on both heads, as written before progress_context
  write_mpe(before, m, "mpe.");
  before.metadata("mpe.heads", R"({"hidden": [7], "activation": "relu", "context_lag": 3})");
  const auto old_context = safetensors::from_bytes(before.to_bytes(), "old");
  CHECK(read_mpe<PixelEncoder<float>>(old_context, "mpe.").progress_sees_context());
}

TEST_CASE("a conv MPE checkpoint keeps its input height: files from before it read as square", "[learn][checkpoint]") {
  using Conv = MotionProgressModel<ConvEncoder<float>>;
  nn::Rng rng(3);
  test::SyntheticVideos v(1, 1, 0);
  const auto& frames = v.motion[0].frames;
  nn::Mat<float> f1, m1, p1, f2, m2, p2;
  Conv::tape_type t1, t2;
  for (int height : {0, 16}) {  // square, and twice as tall as wide (two camera views stacked)
    INFO("input height " << height);
    Conv m(ConvEncoder<float>({.input = 8, .input_height = height, .channels = {3}, .dim = 5}, rng), 6, {.hidden = {7}},
           rng);
    safetensors::Writer w;
    write_mpe(w, m, "mpe.");
    const Conv back = read_mpe<ConvEncoder<float>>(safetensors::from_bytes(w.to_bytes(), "conv"), "mpe.");
    CHECK(back.encoder().config().input_height == height);
    m.forward(frames, f1, m1, p1, t1);
    back.forward(frames, f2, m2, p2, t2);
    CHECK(p1 == p2);
    if (height) continue;
    auto before = to_json(m.encoder().config());  // as written before input_height
    before.erase("input_height");
    w.metadata("mpe.encoder", before.dump());
    CHECK(read_mpe<ConvEncoder<float>>(safetensors::from_bytes(w.to_bytes(), "old"), "mpe.").encoder().input_height() ==
          8);
    for (const char* bad : {"100000", "-3", "\"tall\""}) {
      INFO("input_height " << bad);
      auto j = to_json(m.encoder().config());
      j["input_height"] = nlohmann::json::parse(bad);
      w.metadata("mpe.encoder", j.dump());
      CHECK_THROWS_AS(read_mpe<ConvEncoder<float>>(safetensors::from_bytes(w.to_bytes(), "bad"), "mpe."),
                      format_error);
    }
  }
}

TEST_CASE("a conv MPE checkpoint keeps its keypoint gains: files from before them read without",
          "[learn][checkpoint]") {
  using Conv = MotionProgressModel<ConvEncoder<float>>;
  nn::Rng rng(4);
  test::SyntheticVideos v(1, 1, 0);
  const auto& frames = v.motion[0].frames;
  Conv m(ConvEncoder<float>({.input = 8, .channels = {3}, .dim = 5, .keypoints = true}, rng), 6, {.hidden = {7}}, rng);
  nn::Parameters<float> params;
  m.collect(params);
  for (auto& p : params)
    if (p.name == "encoder.keypoints.gain") *p.value << 0.5f, 2.f, 7.f;  // trained gains, not the initial ones
  safetensors::Writer w;
  write_mpe(w, m, "mpe.");
  const Conv back = read_mpe<ConvEncoder<float>>(safetensors::from_bytes(w.to_bytes(), "keypoints"), "mpe.");
  CHECK(back.encoder().config().keypoints);
  nn::Mat<float> f1, m1, p1, f2, m2, p2;
  Conv::tape_type t1, t2;
  m.forward(frames, f1, m1, p1, t1);
  back.forward(frames, f2, m2, p2, t2);
  CHECK(p1 == p2);
  CHECK(m1 == m2);
  // Without the key (a file from before keypoints) the encoder has none, and then the file's gains and its wider
  // first MLP layer do not fit: refused, not read into the wrong shapes.
  auto before = to_json(m.encoder().config());
  before.erase("keypoints");
  w.metadata("mpe.encoder", before.dump());
  CHECK_THROWS_WITH(read_mpe<ConvEncoder<float>>(safetensors::from_bytes(w.to_bytes(), "old"), "mpe."),
                    Catch::Contains("mpe.encoder.mlp.0.weight") && Catch::Contains("expected [5, 48]"));
  auto j = to_json(m.encoder().config());
  j["keypoints"] = "yes";
  w.metadata("mpe.encoder", j.dump());
  CHECK_THROWS_WITH(read_mpe<ConvEncoder<float>>(safetensors::from_bytes(w.to_bytes(), "bad"), "mpe."),
                    Catch::Contains("mpe.encoder") && Catch::Contains("bad"));
}

TEST_CASE("bad MPE checkpoints give clear errors", "[learn][checkpoint]") {
  Model m = make_model(1);
  SECTION("wrong names") {
    const auto f = safetensors::from_bytes(model_bytes(m, "other."), "renamed");
    CHECK_THROWS_WITH(read_mpe<PixelEncoder<float>>(f, "mpe."), Catch::Contains("'mpe.encoder_type' is missing"));
    safetensors::Writer w;
    w.metadata("mpe.encoder_type", "pixel");
    w.metadata("mpe.encoder", to_json(m.encoder().config()).dump());
    w.metadata("mpe.heads", to_json(m.head_config()).dump());
    w.metadata("mpe.text_dim", "6");
    const auto g = safetensors::from_bytes(w.to_bytes(), "no tensors");
    CHECK_THROWS_WITH(read_mpe<PixelEncoder<float>>(g, "mpe."), Catch::Contains("missing tensor 'mpe.encoder.0.weight'"));
  }
  SECTION("wrong shapes") {
    Model wider = make_model(1, 13);
    safetensors::Writer w;
    nn::Parameters<float> params;
    wider.collect(params);
    nn::write_parameters(w, params, "mpe.");
    w.metadata("mpe.encoder_type", "pixel");
    w.metadata("mpe.encoder", to_json(m.encoder().config()).dump());  // claims 12 hidden units
    w.metadata("mpe.heads", to_json(m.head_config()).dump());
    w.metadata("mpe.text_dim", "6");
    const auto f = safetensors::from_bytes(w.to_bytes(), "shapes");
    CHECK_THROWS_WITH(read_mpe<PixelEncoder<float>>(f, "mpe."), Catch::Contains("mpe.encoder.0.weight") && Catch::Contains("[12, 192]"));
  }
  SECTION("bad metadata") {
    for (auto [key, value] : {std::pair{"mpe.encoder", "{not json"}, {"mpe.encoder", "[1, 2]"},
                              {"mpe.encoder", R"({"input": "big", "hidden": [], "dim": 3, "activation": "relu"})"},
                              {"mpe.heads", R"({"hidden": [], "activation": "swish"})"}, {"mpe.text_dim", "-4"}, {"mpe.encoder_type", "conv"},
                              {"mpe.heads", R"({"hidden": [0], "activation": "relu"})"},
                              {"mpe.heads", R"({"hidden": [], "activation": "relu", "context_lag": -1})"},
                              {"mpe.heads", R"({"hidden": [], "activation": "relu", "context_lag": "two"})"},
                              {"mpe.heads", R"({"hidden": [], "activation": "relu", "progress_context": 1})"},
                              {"mpe.encoder", R"({"input": 100000, "hidden": [], "dim": 3, "activation": "relu"})"}}) {
      INFO(key << " = " << value);
      safetensors::Writer w;
      w.metadata("mpe.encoder_type", "pixel");
    w.metadata("mpe.encoder", to_json(m.encoder().config()).dump());
      w.metadata("mpe.heads", to_json(m.head_config()).dump());
      w.metadata("mpe.text_dim", "6");
      w.metadata(key, value);
      const auto f = safetensors::from_bytes(w.to_bytes(), "metadata");
      CHECK_THROWS_AS(read_mpe<PixelEncoder<float>>(f, "mpe."), format_error);
    }
  }
  SECTION("truncated and garbage files") {
    auto bytes = model_bytes(m);
    for (std::size_t keep : {std::size_t(0), std::size_t(5), std::size_t(40), bytes.size() / 2, bytes.size() - 1}) {
      INFO("kept " << keep << " bytes");
      std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(keep));
      CHECK_THROWS_AS(read_mpe<PixelEncoder<float>>(safetensors::from_bytes(cut, "truncated"), "mpe."), error);
    }
    std::vector<std::uint8_t> garbage(4096);
    nn::Rng rng(3);
    for (auto& b : garbage) b = std::uint8_t(rng.index(256));
    CHECK_THROWS_AS(read_mpe<PixelEncoder<float>>(safetensors::from_bytes(garbage, "garbage"), "mpe."), error);
    CHECK_THROWS_AS(safetensors::open("/nonexistent/victor.safetensors"), io_error);
  }
}

TEST_CASE("an optimiser state without its step is rejected", "[learn][checkpoint]") {
  Model m = make_model(2);
  nn::Parameters<float> params;
  m.collect(params);
  safetensors::Writer w;
  nn::write_parameters(w, params);
  const auto f = safetensors::from_bytes(w.to_bytes(), "no adam");
  CHECK_THROWS_WITH(nn::read_adam_state(f, params), Catch::Contains("no optimiser state"));
  safetensors::Writer w2;
  nn::write_adam_state(w2, params, nn::Adam{}.make_state(params));
  w2.metadata("adam.step", "seven");
  CHECK_THROWS_WITH(nn::read_adam_state(safetensors::from_bytes(w2.to_bytes(), "bad step"), params),
                    Catch::Contains("non-negative integer"));
}
