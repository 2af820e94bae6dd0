// Image decoding against Pillow 9.4's `Image.open(f).convert("RGB")` (fixtures written by
// scripts/fixtures_preprocess.py), PNG round trips, and garbage/truncated/huge files rejected clearly.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "victor/io/image_io.hpp"

namespace {

const std::string dir = VICTOR_FIXTURES_DIR "/clip/images/";

std::vector<std::uint8_t> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int max_abs_difference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  REQUIRE(a.size() == b.size());
  int worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(int(a[i]) - int(b[i])));
  return worst;
}

}  // namespace

TEST_CASE("PNG and BMP in every mode decode exactly as Pillow's convert(\"RGB\")", "[image_io]") {
  for (const std::string name : {"grey.png", "grey_alpha.png", "rgba.png", "palette.png", "rgb.png", "rgb.bmp"}) {
    INFO(name);
    const victor::Image img = victor::io::load_image(dir + name);
    CHECK(img.width == 23);
    CHECK(img.height == 17);
    CHECK(img.channels == 3);
    const auto stem = name.substr(0, name.find('.'));
    const auto ext = name.substr(name.find('.') + 1);
    CHECK(img.pixels == slurp(dir + stem + "_" + ext + ".rgb"));
  }
}

TEST_CASE("JPEG decodes close to Pillow (libjpeg-turbo) where stb's IDCT rounds differently", "[image_io]") {
  const victor::Image img = victor::io::load_image(dir + "rgb.jpg");
  REQUIRE(img.channels == 3);
  // Two decoders of the same 4:4:4 file differ only by IDCT rounding: a level or two per sample.
  CHECK(max_abs_difference(img.pixels, slurp(dir + "rgb_jpg.rgb")) <= 3);
}

TEST_CASE("encode_png round-trips 1 to 4 channels and honours the row stride", "[image_io]") {
  for (int channels = 1; channels <= 4; ++channels) {
    const int w = 7, h = 5, stride = w * channels + 3;
    std::vector<std::uint8_t> buffer(std::size_t(stride) * h, 0xEE);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w * channels; ++x) buffer[std::size_t(y) * stride + x] = std::uint8_t(x * 31 + y * 7);
    const victor::ImageView view{buffer.data(), w, h, channels, stride};
    const victor::Image back = victor::io::decode_image(victor::io::encode_png(view));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* p = view.pixel(x, y);
        const std::uint8_t* q = back.view().pixel(x, y);
        // Decoding to RGB replicates grey and drops alpha.
        for (int c = 0; c < 3; ++c) REQUIRE(q[c] == p[channels < 3 ? 0 : c]);
      }
  }
  const auto path = std::filesystem::temp_directory_path() / ("victor_io_" + std::to_string(::getpid()) + ".png");
  const victor::Image img = victor::io::load_image(dir + "rgb.png");
  victor::io::save_png(path, img.view());
  CHECK(victor::io::load_image(path).pixels == img.pixels);
  std::filesystem::remove(path);
  CHECK_THROWS_AS(victor::io::encode_png(victor::ImageView{}), victor::shape_error);
}

TEST_CASE("missing, garbage, truncated and huge images raise clear errors", "[image_io][errors]") {
  using victor::io::decode_image;
  CHECK_THROWS_AS(victor::io::load_image("/nonexistent/cat.png"), victor::io_error);
  CHECK_THROWS_WITH(decode_image(std::vector<std::uint8_t>{}), Catch::Contains("unknown signature"));
  const std::string text = "this is not an image at all";
  CHECK_THROWS_WITH(decode_image({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}, "notes.txt"),
                    Catch::Contains("notes.txt") && Catch::Contains("not a PNG, JPEG or BMP"));

  for (const std::string name : {"rgb.png", "rgb.jpg", "rgb.bmp", "palette.png"}) {
    INFO(name);
    const auto good = slurp(dir + name);
    // Every strict prefix that still carries the signature: truncated, never a partial image.
    for (std::size_t n = 0; n + 1 < good.size(); ++n) {
      const std::span<const std::uint8_t> cut(good.data(), n);
      INFO(n << " of " << good.size() << " bytes");
      REQUIRE_THROWS_AS(decode_image(cut, name), victor::format_error);
    }
  }

  // A PNG header promising 10000 x 10000 pixels is refused before anything is allocated.
  auto png = slurp(dir + "rgb.png");
  for (int i : {16, 20}) {  // IHDR width and height, big-endian
    png[i] = 0x00;
    png[i + 1] = 0x00;
    png[i + 2] = 0x27;
    png[i + 3] = 0x10;
  }
  CHECK_THROWS_WITH(decode_image(png, "huge.png"), Catch::Contains("exceeds the limit"));

  std::mt19937 rng(3);
  for (const std::string name : {"rgb.png", "rgb.jpg", "rgb.bmp"}) {
    const auto good = slurp(dir + name);
    for (int trial = 0; trial < 300; ++trial) {
      auto bytes = good;
      for (int k = 0; k < 3; ++k) bytes[4 + rng() % (bytes.size() - 4)] = std::uint8_t(rng());
      try {
        (void)decode_image(bytes, name);
      } catch (const victor::format_error&) {
        // Corrupt pixels may still decode; corrupt structure must be a format_error, never a crash.
      }
    }
  }
}
