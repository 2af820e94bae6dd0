// The MPE's analytic gradients (§4.3 losses, the progress anchor and the progress contrast, through both heads and
// the trainable pixel encoder, with and without a motion context) against central finite differences in double
// precision.
#ifdef _OPENMP
#include <omp.h>
#endif

#include <cmath>
#include <map>

#include <catch2/catch.hpp>

#include "gradient_check.hpp"
#include "victor/encoders/conv_encoder.hpp"
#include "victor/encoders/frozen.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/motion/losses.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/similarity/cosine.hpp"
#include "victor/similarity/negative_l2.hpp"

using namespace victor;

namespace {

struct Fixture {
  std::vector<Image> images;
  std::vector<ImageView> views, context;  // context: each frame's context frame, for a context lag
  std::vector<TripletLabel> labels{
      {0, 2, true, {0.1f, 0.4f, 0.9f}}, {1, 0, true}, {2, 1, true, {0, 0.2f, 0.3f}}, {3, 1, false}, {3, 0, false}};
  nn::Mat<double> text;

  Fixture() {
    nn::Rng rng(11);
    for (std::size_t i = 0; i < 6 * labels.size(); ++i) {
      Image im(12, 10);
      for (auto& px : im.pixels) px = std::uint8_t(rng.index(256));
      images.push_back(std::move(im));
    }
    for (std::size_t i = 0; i < images.size(); ++i) (i < 3 * labels.size() ? views : context).push_back(images[i].view());
    text.resize(4, 6);
    nn::fill_uniform(text, 1.5, rng);
  }
};

template <class Model, class S>
// floor: the denominator's lower bound, for entries so small that finite differences only see rounding.
void check_gradients(Model& model, const S& sim, const MpeLossWeights& w, double floor = 1e-7) {
  Fixture fx;
  nn::Parameters<double> params;
  model.collect(params);
  const auto context = model.context_lag() ? std::span<const ImageView>(fx.context) : std::span<const ImageView>();
  auto loss = [&] {
    nn::Mat<double> F, M, P, dF, dM, dP;
    typename Model::tape_type tape;
    model.forward(fx.views, context, F, M, P, tape);
    return mpe_losses(sim, F, M, P, fx.text, fx.labels, w, dF, dM, dP).total;
  };
  nn::Mat<double> F, M, P, dF, dM, dP;
  typename Model::tape_type tape;
  model.forward(fx.views, context, F, M, P, tape);
  const auto L = mpe_losses(sim, F, M, P, fx.text, fx.labels, w, dF, dM, dP);
  REQUIRE(L.total > 0);
  nn::zero_grad(params);
  model.backward(F, tape, dF, dM, dP);
  std::string where;
  const double err = test::max_gradient_error(params, loss, 1e-5, floor, &where);
  INFO("worst: " << where);
  CHECK(err < 1e-4);
}

const MpeLossWeights term_weights[] = {{1, 0, 0},         {0, 1, 0},         {0, 0, 1},
                                       {1, 1, 1},         {0.5, 2, 1.5},     {0, 0, 0, 1, 2.5},
                                       {0, 0, 0, 0, 1, 1.3}, {0.5, 2, 1.5, 0.7, 4, 0.8}};

}  // namespace

// With a motion context the encoder's gradient comes through both the frame and its context frame.
TEST_CASE("each MPE loss and L_total, with and without a motion context: analytic gradients of heads and pixel "
          "encoder match finite differences",
          "[learn][gradient]") {
  // (lag, whether the progress head sees the context): the single frame, both heads, the motion head alone
  for (auto [lag, progress_context] : {std::pair{0, true}, {2, true}, {2, false}})
    for (const auto& w : term_weights) {
      INFO("context lag " << lag << (progress_context ? "" : " (motion head only)") << ", weights " << w.tcn << " "
                          << w.mcn << " " << w.lfcn << " " << w.anchor << " " << w.progress_contrast);
      nn::Rng rng(5);
      PixelEncoder<double> enc({.input = 4, .hidden = {7}, .dim = 8, .activation = nn::Activation::tanh}, rng);
      MotionProgressModel<PixelEncoder<double>> model(
          enc, 6,
          {.hidden = {9}, .activation = nn::Activation::gelu, .context_lag = lag, .progress_context = progress_context},
          rng);
      check_gradients(model, NegativeL2{}, w);
      check_gradients(model, Cosine{}, w);
    }
}

TEST_CASE("a frozen encoder with a motion context trains the heads with exact gradients", "[learn][gradient]") {
  nn::Rng rng(10);
  using Enc = Frozen<PixelEncoder<double>>;
  MotionProgressModel<Enc, double> frozen(Enc(PixelEncoder<double>({.input = 4, .hidden = {}, .dim = 8}, rng)), 6,
                                          {.hidden = {}, .context_lag = 1}, rng);
  check_gradients(frozen, Cosine{}, {});
}

TEST_CASE("a motion context needs one context frame per frame", "[learn][gradient]") {
  nn::Rng rng(12);
  Fixture fx;
  nn::Mat<double> F, M, P;
  MotionProgressModel<PixelEncoder<double>> with(PixelEncoder<double>({.input = 4, .hidden = {}, .dim = 8}, rng), 6,
                                                 {.hidden = {}, .context_lag = 3}, rng);
  MotionProgressModel<PixelEncoder<double>>::tape_type tape;
  CHECK_THROWS_WITH(with.forward(fx.views, F, M, P, tape), Catch::Contains("0 context frames for 15 frames at context lag 3"));
  CHECK_THROWS_AS(with.forward(fx.views, std::span<const ImageView>(fx.context).first(4), F, M, P, tape), shape_error);
  MotionProgressModel<PixelEncoder<double>> without(PixelEncoder<double>({.input = 4, .hidden = {}, .dim = 8}, rng), 6,
                                                    {.hidden = {}}, rng);
  CHECK_THROWS_AS(without.forward(fx.views, fx.context, F, M, P, tape), shape_error);
  CHECK_THROWS_AS(MotionProgressModel<PixelEncoder<double>>(PixelEncoder<double>({.input = 4, .hidden = {}, .dim = 8}, rng),
                                                            6, {.hidden = {}, .context_lag = -1}, rng),
                  shape_error);
}

TEST_CASE("with the context on the motion head only, progress reads the single frame and motion the context",
          "[learn][gradient]") {
  nn::Rng rng(13);
  Fixture fx;
  MotionProgressModel<PixelEncoder<double>> model(PixelEncoder<double>({.input = 4, .hidden = {}, .dim = 8}, rng), 6,
                                                  {.hidden = {5}, .context_lag = 2, .progress_context = false}, rng);
  CHECK(model.context_lag() == 2);
  CHECK_FALSE(model.progress_sees_context());
  const std::vector<ImageView> reversed(fx.views.rbegin(), fx.views.rend());
  nn::Mat<double> F1, M1, P1, F2, M2, P2;
  MotionProgressModel<PixelEncoder<double>>::tape_type t1, t2;
  model.forward(fx.views, fx.context, F1, M1, P1, t1);
  model.forward(fx.views, reversed, F2, M2, P2, t2);
  CHECK(P1 == P2);                                // the context frames do not reach the progress head
  CHECK((M1 - M2).cwiseAbs().maxCoeff() > 1e-6);  // but they do reach the motion head
  nn::Parameters<double> params;
  model.collect(params);
  std::map<std::string, std::vector<std::int64_t>> shapes;
  for (const auto& p : params) shapes[p.name] = p.shape;
  CHECK(shapes.at("progress_head.0.weight") == std::vector<std::int64_t>{5, 8});  // f alone
  CHECK(shapes.at("motion_head.0.weight") == std::vector<std::int64_t>{5, 16});   // [f, f - fc]
}

TEST_CASE("the convolutional encoder's im2col/col2im backward matches finite differences", "[learn][gradient]") {
  // Square input, and a taller one (input_height: frames of camera views stacked), whose rows and columns differ.
  // With keypoints, the spatial softmax's gradient joins the last map's before its ReLU, and its gains train;
  // height 14 is two square views, each with keypoints of its own.
  for (bool keypoints : {false, true})
    for (int height : {0, 11, 14})
      for (const auto& w : {term_weights[0], term_weights[3]}) {
        INFO("input height " << height << ", keypoints " << keypoints);
        nn::Rng rng(height == 14 ? 7 : 6);  // seed 6 at 14 puts a ReLU within 1e-5 of its kink (fine at 1e-7)
        ConvEncoder<double> enc({.input = 7, .input_height = height, .channels = {3, 4}, .kernel = 3, .stride = 2,
                                 .pad = 1, .hidden = {5}, .dim = 8, .keypoints = keypoints},
                                rng);
        CHECK(enc.input_height() == (height ? height : 7));
        nn::Parameters<double> params;
        enc.collect(params, "");
        CHECK(params.size() == (keypoints ? 9u : 8u));  // 2 convolutions and 2 MLP layers of 2, and the gains
        // The MLP reads the last map, 4 channels of 2 x 2 (7 x 7 input), 3 x 2 (7 x 11) or 4 x 2 (7 x 14), and
        // 2 coordinates per channel and view.
        const int map = 4 * 2 * (height == 11 ? 3 : height == 14 ? 4 : 2), views = height == 14 ? 2 : 1;
        CHECK(params[keypoints ? 5 : 4].shape == std::vector<std::int64_t>{5, map + (keypoints ? 8 * views : 0)});
        MotionProgressModel<ConvEncoder<double>> model(enc, 6, {.hidden = {9}}, rng);
        check_gradients(model, NegativeL2{}, w, 1e-5);  // many entries behind zero padding and ReLU are ~1e-7
      }
  nn::Rng rng(1);
  CHECK_THROWS_AS(ConvEncoder<double>({.input = 2, .channels = {4}, .kernel = 5, .stride = 1, .pad = 0}, rng), shape_error);
  CHECK_THROWS_AS(ConvEncoder<double>({.input = 8, .input_height = -1, .channels = {4}}, rng), shape_error);
  // Two views of 4 x 4 end in a 1 x 1 map, which has no row for each view's keypoints.
  CHECK_THROWS_WITH(ConvEncoder<double>({.input = 4, .input_height = 8, .channels = {2, 2, 2}, .kernel = 3, .stride = 2,
                                         .pad = 1, .keypoints = true},
                                        rng),
                    Catch::Contains("1 rows do not split into 2 views"));
}

TEST_CASE("a batch large enough for parallel blocks gives exact gradients and the same bits on any number of threads",
          "[learn][gradient]") {
  const bool keypoints = GENERATE(false, true);
  INFO("keypoints " << keypoints);
  nn::Rng rng(7);
  ConvEncoder<double> enc({.input = 6, .channels = {3, 4}, .kernel = 3, .stride = 2, .pad = 1, .hidden = {}, .dim = 5,
                           .keypoints = keypoints},
                          rng);
  std::vector<Image> images;
  for (int i = 0; i < 37; ++i) {  // above nn::conv_parallel_images, in blocks of 9 and 10 images
    Image im(6, 6);
    for (auto& px : im.pixels) px = std::uint8_t(rng.index(256));
    images.push_back(std::move(im));
  }
  std::vector<ImageView> views;
  for (const auto& im : images) views.push_back(im.view());
  nn::Mat<double> weights(37, 5);  // loss = sum of f * weights
  nn::fill_uniform(weights, 1.0, rng);
  nn::Parameters<double> params;
  enc.collect(params, "");
  auto loss = [&] {
    nn::Mat<double> f;
    ConvEncoder<double>::tape_type tape;
    enc.forward(views, f, tape);
    return (f.array() * weights.array()).sum();
  };
  auto gradients = [&] {
    nn::Mat<double> f;
    ConvEncoder<double>::tape_type tape;
    enc.forward(views, f, tape);
    nn::zero_grad(params);
    enc.backward(tape, weights);
    std::vector<nn::Mat<double>> out;
    for (const auto& p : params) out.push_back(*p.grad);
    return std::make_pair(f, out);
  };
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto serial = gradients();
  omp_set_num_threads(3);
  const auto parallel = gradients();
  omp_set_num_threads(threads);
  CHECK(serial.first == parallel.first);
  for (std::size_t i = 0; i < params.size(); ++i) CHECK(serial.second[i] == parallel.second[i]);
#endif
  gradients();
  std::string where;
  const double err = test::max_gradient_error(params, loss, 1e-5, 1e-5, &where);
  INFO("worst: " << where);
  CHECK(err < 1e-4);
}

TEST_CASE("the spatial softmax puts a channel's keypoint where its map peaks and sharpens with its gain",
          "[learn][gradient]") {
  // A 3 high x 5 wide map of 2 channels, for 2 images: channel 0 peaks at column 4 of row 0 (x = 1, y = -1) in
  // image 0 and at column 1 of row 2 (x = -0.5, y = 1) in image 1; channel 1 is flat (its keypoint the centre).
  nn::SpatialSoftmax<double> softmax(3, 5, 2);
  nn::Mat<double> map = nn::Mat<double>::Zero(2 * 15, 2);
  map(0 * 5 + 4, 0) = 30;
  map(15 + 2 * 5 + 1, 0) = 30;
  nn::Mat<double> p, keypoints;
  softmax.forward(map, 2, p, keypoints);
  CHECK(keypoints(0, 0) == Approx(1).margin(1e-9));
  CHECK(keypoints(0, 1) == Approx(-1).margin(1e-9));
  CHECK(keypoints(1, 0) == Approx(-0.5).margin(1e-9));
  CHECK(keypoints(1, 1) == Approx(1).margin(1e-9));
  for (int n : {0, 1}) {
    CHECK(keypoints(n, 2) == Approx(0).margin(1e-12));
    CHECK(keypoints(n, 3) == Approx(0).margin(1e-12));
    CHECK(p.middleRows(n * 15, 15).colwise().sum().isApproxToConstant(1.0, 1e-12));
  }
  // A weak peak (1 against 0) pulls the keypoint only part of the way; a gain of 30 makes it the strong one.
  map(0 * 5 + 4, 0) = 1;
  softmax.forward(map, 2, p, keypoints);
  CHECK(keypoints(0, 0) > 0.05);
  CHECK(keypoints(0, 0) < 0.5);
  softmax.gain(0, 0) = 30;
  softmax.forward(map, 2, p, keypoints);
  CHECK(keypoints(0, 0) == Approx(1).margin(1e-9));
  // A one-pixel map has its keypoint at 0, whatever it holds.
  nn::SpatialSoftmax<double> single(1, 1, 1);
  single.forward(nn::Mat<double>::Constant(1, 1, 5.0), 1, p, keypoints);
  CHECK(keypoints(0, 0) == 0);
  CHECK(keypoints(0, 1) == 0);
}

TEST_CASE("a frozen encoder trains the heads only, with exact gradients", "[learn][gradient]") {
  nn::Rng rng(8);
  using Enc = Frozen<PixelEncoder<double>>;
  Enc enc(PixelEncoder<double>({.input = 4, .hidden = {}, .dim = 8}, rng));
  MotionProgressModel<Enc, double> model(enc, 6, {.hidden = {}}, rng);
  static_assert(!MotionProgressModel<Enc, double>::trains_encoder);
  static_assert(MotionProgressModel<PixelEncoder<double>>::trains_encoder);
  nn::Parameters<double> params;
  model.collect(params);
  CHECK(params.size() == 4);  // one FC layer per head, the paper's architecture
  check_gradients(model, NegativeL2{}, {});
}

// L_pcn = softplus(S(p_k, l^{≠b}) - S(p_k, l^b)) of each motion video's latest frame k: the value and which rows
// it reads, against the definition evaluated here.
TEST_CASE("the progress contrast reads only the latest frame of motion videos, and only when weighted",
          "[learn][gradient]") {
  nn::Mat<double> F(6, 3), M(6, 4), P(6, 4), text(3, 4), dF, dM, dP;
  F.setRandom(); M.setRandom(); P.setRandom(); text.setRandom();
  const std::vector<TripletLabel> labels{{0, 1, true}, {2, 0, false}};
  const NegativeL2 sim;
  const double expected = std::log1p(std::exp(sim(P.row(2), text.row(1)) - sim(P.row(2), text.row(0))));
  const MpeLossWeights only{.tcn = 0, .mcn = 0, .lfcn = 0, .progress_contrast = 2};
  const auto L = mpe_losses(sim, F, M, P, text, labels, only, dF, dM, dP);
  CHECK(L.pcn == Approx(expected).epsilon(1e-12));
  CHECK(L.total == Approx(2 * expected).epsilon(1e-12));
  for (Eigen::Index r : {0, 1, 3, 4, 5}) CHECK(dP.row(r).isZero());  // frames i, j and the arbitrary video
  CHECK_FALSE(dP.row(2).isZero());
  CHECK(mpe_losses(sim, F, M, P, text, labels, {}, dF, dM, dP).pcn == 0);  // the paper's L_total
}

TEST_CASE("mpe_losses rejects mismatched batches, text rows and an anchor range that is not positive", "[learn][gradient]") {
  nn::Mat<double> F(6, 3), M(6, 4), P(6, 4), text(3, 4), dF, dM, dP;
  F.setRandom(); M.setRandom(); P.setRandom(); text.setRandom();
  std::vector<TripletLabel> ok{{0, 1, true}, {2, 0, false}}, bad{{0, 5, true}, {2, 0, false}};
  CHECK_NOTHROW(mpe_losses(NegativeL2{}, F, M, P, text, ok, {}, dF, dM, dP));
  CHECK_THROWS_WITH(mpe_losses(NegativeL2{}, F, M, P, text, bad, {}, dF, dM, dP), Catch::Contains("text rows"));
  std::vector<TripletLabel> three{{0, 1, true}, {0, 1, true}, {0, 1, true}};
  CHECK_THROWS_AS(mpe_losses(NegativeL2{}, F, M, P, text, three, {}, dF, dM, dP), shape_error);
  for (double range : {0.0, -2.0, std::nan("")})  // the anchor's R must be a positive distance
    CHECK_THROWS_WITH(mpe_losses(NegativeL2{}, F, M, P, text, ok, {.anchor = 1, .anchor_range = range}, dF, dM, dP),
                      Catch::Contains("anchor_range"));
  CHECK_NOTHROW(mpe_losses(NegativeL2{}, F, M, P, text, ok, {.anchor = 0, .anchor_range = 0}, dF, dM, dP));  // unused
}
