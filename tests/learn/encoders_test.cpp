// Encoders for training: the pixel encoder and Frozen<E> against the ImageEncoder concept, the hash text
// encoder's determinism and geometry, and bilinear crops.
#include <thread>

#include <catch2/catch.hpp>

#include "victor/concepts.hpp"
#include "victor/encoders/frozen.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/stage/crop.hpp"

using namespace victor;

static_assert(ImageEncoder<PixelEncoder<float>>);
static_assert(ImageEncoder<Frozen<PixelEncoder<float>>>);
static_assert(encoder_traits<PixelEncoder<float>>::trainable);
static_assert(encoder_traits<PixelEncoder<double>>::trainable);
static_assert(!encoder_traits<Frozen<PixelEncoder<float>>>::trainable);
static_assert(TextEncoder<HashTextEncoder>);
static_assert(!ImageEncoder<HashTextEncoder>);
static_assert(!TextEncoder<PixelEncoder<float>>);

namespace {
Image gradient_image(int w, int h) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = im.pixel(x, y);
      p[0] = std::uint8_t(x * 4), p[1] = std::uint8_t(y * 4), p[2] = std::uint8_t((x + y) * 2);
    }
  return im;
}
}  // namespace

TEST_CASE("the hash text encoder is deterministic, normalised and word-sensitive", "[learn][encoders]") {
  const HashTextEncoder text{.width = 32, .scale = 8};
  const std::vector<std::string> texts{"reach the box holder back", "Reach the BOX holder, back!", "reach the box holder front",
                                       "pull the drawer out", ""};
  Matrix a, b;
  text.encode(texts, a);
  text.encode(texts, b);
  REQUIRE(a.rows() == 5);
  REQUIRE(a.cols() == 32);
  CHECK(a == b);
  for (Eigen::Index r = 0; r < a.rows(); ++r) CHECK(a.row(r).norm() == Approx(8.0f));
  CHECK((a.row(0) - a.row(1)).norm() < 1e-5f);  // case and punctuation do not matter
  const float near = (a.row(0) - a.row(2)).norm(), far = (a.row(0) - a.row(3)).norm();
  CHECK(near > 1.0f);   // distinct strings stay apart
  CHECK(near < far);    // shared words bring them closer
  HashTextEncoder other = text;
  other.seed = 1;
  Matrix c;
  other.encode(texts, c);
  CHECK((c.row(0) - a.row(0)).norm() > 1.0f);
  CHECK_THROWS_AS((HashTextEncoder{.width = 0}.encode(texts, c)), shape_error);
}

TEST_CASE("crops sample bilinearly at pixel centres", "[learn][encoders]") {
  const Image im = gradient_image(16, 8);
  std::vector<float> out(8 * 4 * 3);
  crop_resize(im.view(), whole_image(im.view()), 8, 4, out.data());
  // Halving averages 2x2 blocks: red of output (0, 0) is the mean of x = 0 and 1, i.e. 2/255 - 0.5.
  CHECK(out[0] == Approx(2.0f / 255 - 0.5f));
  CHECK(out[3 * 7] == Approx(58.0f / 255 - 0.5f));  // x = 14, 15
  std::vector<float> same(16 * 8 * 3);
  crop_resize(im.view(), whole_image(im.view()), 16, 8, same.data());
  CHECK(same[3 * 5 + 1] == Approx(0.0f / 255 - 0.5f));  // identity size copies pixels
  CHECK(same[(16 * 3 + 5) * 3 + 1] == Approx(12.0f / 255 - 0.5f));
  const Box b = with_margin({4, 2, 8, 6}, 0.5f, im.view());
  CHECK(b.x0 == 2);
  CHECK(b.y1 == 8);  // clipped to the image
  CHECK_THROWS_AS(crop_resize(im.view(), Box{3, 3, 3, 5}, 4, 4, out.data()), shape_error);
  CHECK_THROWS_AS(crop_resize(ImageView{}, Box{0, 0, 1, 1}, 4, 4, out.data()), shape_error);
  Image grey(4, 4, 1);
  std::vector<float> g(3 * 4);
  CHECK_NOTHROW(crop_resize(grey.view(), whole_image(grey.view()), 2, 2, g.data()));
  Image two(4, 4, 2);
  CHECK_THROWS_AS(crop_resize(two.view(), whole_image(two.view()), 2, 2, g.data()), shape_error);
}

TEST_CASE("the pixel encoder encodes any frame size, identically from several threads", "[learn][encoders]") {
  nn::Rng rng(2);
  const PixelEncoder<float> enc({.input = 8, .hidden = {16}, .dim = 12}, rng);
  const Image small = gradient_image(16, 16), big = gradient_image(64, 48);
  const std::vector<ImageView> batch{small.view(), big.view(), small.view()};
  Matrix out;
  enc.encode(batch, out);
  REQUIRE(out.rows() == 3);
  REQUIRE(out.cols() == 12);
  CHECK(out.row(0) == out.row(2));
  Matrix a, b;
  std::thread t1([&] { for (int i = 0; i < 20; ++i) enc.encode(batch, a); });
  std::thread t2([&] { for (int i = 0; i < 20; ++i) enc.encode(batch, b); });
  t1.join();
  t2.join();
  CHECK(a == out);
  CHECK(b == out);
  const Frozen<PixelEncoder<float>> frozen = freeze(enc);
  Matrix f;
  frozen.encode(batch, f);
  CHECK(f == out);
  CHECK(frozen.dim() == 12);
  CHECK_THROWS_AS(PixelEncoder<float>({.input = 0}, rng), shape_error);
}
