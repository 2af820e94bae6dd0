// CLIP preprocessing against Pillow 9.4 (Image.resize BICUBIC) with torchvision's Resize/CenterCrop arithmetic
// and ToTensor/Normalize in fp32: fixtures from scripts/fixtures_preprocess.py, compared byte for byte.
#include <catch2/catch.hpp>

#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include "victor/encoders/clip/preprocess.hpp"

using victor::clip::Preprocessor;

namespace {

const std::string dir = VICTOR_FIXTURES_DIR "/clip/preprocess/";

nlohmann::json cases() {
  std::ifstream in(dir + "cases.json");
  REQUIRE(in);
  return nlohmann::json::parse(in)["cases"];
}

std::size_t differing_bytes(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
  REQUIRE(a.size() == b.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

// The formula images of scripts/fixtures_preprocess.py (formula_image).
victor::Image formula_image(int w, int h, int kind) {
  victor::Image img(w, h, 3);
  for (std::uint32_t y = 0; y < std::uint32_t(h); ++y)
    for (std::uint32_t x = 0; x < std::uint32_t(w); ++x)
      for (std::uint32_t c = 0; c < 3; ++c) {
        const std::uint32_t hashed = (x * 73856093u) ^ (y * 19349663u) ^ (c * 83492791u);
        img.pixel(int(x), int(y))[c] = std::uint8_t(kind == 0 ? (hashed >> 11) & 255u : ((x + 2 * y + 50 * c) * 3) & 255u);
      }
  return img;
}

}  // namespace

TEST_CASE("a sweep of 48 sizes, 1x1 to 1500x224, matches Pillow's CRC-32 exactly", "[preprocess]") {
  std::ifstream in(dir + "sweep.json");
  REQUIRE(in);
  const auto sweep = nlohmann::json::parse(in)["cases"];
  REQUIRE(sweep.size() >= 40);
  const Preprocessor pre;
  victor::clip::PreprocessScratch scratch;
  std::vector<std::uint8_t> crop(224 * 224 * 3);
  for (const auto& c : sweep) {
    const int w = c["width"].get<int>(), h = c["height"].get<int>();
    INFO(w << "x" << h << " kind " << c["kind"].get<int>());
    pre.crop_rgb(formula_image(w, h, c["kind"].get<int>()).view(), crop, scratch);
    CHECK(crc32(0, crop.data(), uInt(crop.size())) == c["crc32"].get<std::uint32_t>());
  }
}

TEST_CASE("resize + centre crop equal Pillow 9.4 bit for bit, upscaled and downscaled", "[preprocess]") {
  const Preprocessor pre;
  victor::clip::PreprocessScratch scratch;
  std::vector<std::uint8_t> crop(224 * 224 * 3);
  const auto all = cases();
  REQUIRE(all.size() >= 8);
  for (const auto& c : all) {
    INFO(c["src"].get<std::string>());
    const victor::Image src = victor::io::load_image(dir + c["src"].get<std::string>());
    REQUIRE(src.width == c["width"].get<int>());
    REQUIRE(src.height == c["height"].get<int>());
    const auto g = pre.geometry(src.width, src.height);
    CHECK(g.resized_width == c["resized_width"].get<int>());
    CHECK(g.resized_height == c["resized_height"].get<int>());
    CHECK(g.left == c["crop_left"].get<int>());
    CHECK(g.top == c["crop_top"].get<int>());
    pre.crop_rgb(src.view(), crop, scratch);
    const victor::Image expected = victor::io::load_image(dir + c["out"].get<std::string>());
    REQUIRE(expected.pixels.size() == crop.size());
    CHECK(differing_bytes(crop, expected.pixels) == 0);
  }
}

TEST_CASE("normalised CHW floats equal torchvision's ToTensor + Normalize in fp32", "[preprocess]") {
  const Preprocessor pre;
  std::vector<float> out(pre.output_size());
  for (const auto& c : cases()) {
    INFO(c["src"].get<std::string>());
    pre(std::filesystem::path(dir + c["src"].get<std::string>()), out);
    const auto& sample = c["normalized_sample"];
    for (std::size_t k = 0; k < sample["index"].size(); ++k)
      REQUIRE(out[sample["index"][k].get<std::size_t>()] == Approx(sample["value"][k].get<double>()).margin(1e-6));
    for (std::size_t ch = 0; ch < 3; ++ch) {
      double sum = 0;
      for (std::size_t i = 0; i < 224 * 224; ++i) sum += out[ch * 224 * 224 + i];
      CHECK(sum == Approx(c["normalized_channel_sum"][ch].get<double>()).margin(1e-6 * 224 * 224));
    }
  }
}

TEST_CASE("raw frames: strided RGBA and grey views give what RGB gives", "[preprocess]") {
  const Preprocessor pre;
  victor::clip::PreprocessScratch scratch;
  const victor::Image src = victor::io::load_image(dir + "src_300x199.png");
  std::vector<std::uint8_t> reference(224 * 224 * 3), crop(224 * 224 * 3);
  pre.crop_rgb(src.view(), reference, scratch);

  const int stride = src.width * 4 + 12;
  std::vector<std::uint8_t> rgba(std::size_t(stride) * src.height, 0x55);
  for (int y = 0; y < src.height; ++y)
    for (int x = 0; x < src.width; ++x) {
      std::copy_n(src.view().pixel(x, y), 3, &rgba[std::size_t(y) * stride + std::size_t(x) * 4]);
      rgba[std::size_t(y) * stride + std::size_t(x) * 4 + 3] = std::uint8_t(x * 7);  // alpha is ignored
    }
  pre.crop_rgb(victor::ImageView{rgba.data(), src.width, src.height, 4, stride}, crop, scratch);
  CHECK(differing_bytes(crop, reference) == 0);

  // A grey frame is its own value in each of R, G and B: equal to an RGB image of three identical planes.
  victor::Image grey(src.width, src.height, 1), grey_rgb(src.width, src.height, 3);
  for (int y = 0; y < src.height; ++y)
    for (int x = 0; x < src.width; ++x) {
      *grey.pixel(x, y) = src.view().pixel(x, y)[1];
      std::fill_n(grey_rgb.pixel(x, y), 3, src.view().pixel(x, y)[1]);
    }
  pre.crop_rgb(grey.view(), crop, scratch);
  pre.crop_rgb(grey_rgb.view(), reference, scratch);
  CHECK(differing_bytes(crop, reference) == 0);

  const victor::Matrix m = pre(src.view());
  CHECK(m.rows() == 3);
  CHECK(m.cols() == 224 * 224);
}

TEST_CASE("the crop offset rounds halves to even like Python's round()", "[preprocess]") {
  const Preprocessor pre;
  // 301 - 224 = 77: 38.5 -> 38; 303 - 224 = 79: 39.5 -> 40; 302 -> 39.
  CHECK(pre.geometry(224, 301).top == 38);
  CHECK(pre.geometry(224, 303).top == 40);
  CHECK(pre.geometry(224, 302).top == 39);
  // int(224 * 500 / 223) = 502 (truncated, not rounded: 502.2).
  CHECK(pre.geometry(500, 223).resized_width == 502);
  CHECK(pre.geometry(223, 500).resized_height == 502);
}

TEST_CASE("bad frames and buffers raise shape errors", "[preprocess][errors]") {
  const Preprocessor pre;
  std::vector<float> out(pre.output_size());
  CHECK_THROWS_AS(pre(victor::ImageView{}, out), victor::shape_error);
  const victor::Image two(8, 8, 2);
  CHECK_THROWS_AS(pre(two.view(), out), victor::shape_error);
  const victor::Image ok(8, 8, 3);
  std::vector<float> small(10);
  CHECK_THROWS_AS(pre(ok.view(), small), victor::shape_error);
  CHECK_THROWS_AS(pre.geometry(1, 1 << 30), victor::shape_error);
  CHECK_THROWS_AS(pre(std::filesystem::path("/nonexistent.png"), out), victor::io_error);
}
