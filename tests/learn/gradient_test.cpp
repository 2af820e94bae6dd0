// The MPE's analytic gradients (§4.3 losses through both heads and the trainable pixel encoder) against
// central finite differences in double precision.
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
  std::vector<ImageView> views;
  std::vector<TripletLabel> labels{{0, 2, true}, {1, 0, true}, {2, 1, true}, {3, 1, false}, {3, 0, false}};
  nn::Mat<double> text;

  Fixture() {
    nn::Rng rng(11);
    for (std::size_t i = 0; i < 3 * labels.size(); ++i) {
      Image im(12, 10);
      for (auto& px : im.pixels) px = std::uint8_t(rng.index(256));
      images.push_back(std::move(im));
    }
    for (const auto& im : images) views.push_back(im.view());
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
  auto loss = [&] {
    nn::Mat<double> F, M, P, dF, dM, dP;
    typename Model::tape_type tape;
    model.forward(fx.views, F, M, P, tape);
    return mpe_losses(sim, F, M, P, fx.text, fx.labels, w, dF, dM, dP).total;
  };
  nn::Mat<double> F, M, P, dF, dM, dP;
  typename Model::tape_type tape;
  model.forward(fx.views, F, M, P, tape);
  const auto L = mpe_losses(sim, F, M, P, fx.text, fx.labels, w, dF, dM, dP);
  REQUIRE(L.total > 0);
  nn::zero_grad(params);
  model.backward(F, tape, dF, dM, dP);
  std::string where;
  const double err = test::max_gradient_error(params, loss, 1e-5, floor, &where);
  INFO("worst: " << where);
  CHECK(err < 1e-4);
}

const MpeLossWeights term_weights[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {0.5, 2, 1.5}};

}  // namespace

TEST_CASE("each MPE loss and L_total: analytic gradients of heads and pixel encoder match finite differences",
          "[learn][gradient]") {
  for (const auto& w : term_weights) {
    INFO("weights " << w.tcn << " " << w.mcn << " " << w.lfcn);
    nn::Rng rng(5);
    PixelEncoder<double> enc({.input = 4, .hidden = {7}, .dim = 8, .activation = nn::Activation::tanh}, rng);
    MotionProgressModel<PixelEncoder<double>> model(enc, 6, {.hidden = {9}, .activation = nn::Activation::gelu}, rng);
    check_gradients(model, NegativeL2{}, w);
    check_gradients(model, Cosine{}, w);
  }
}

TEST_CASE("the convolutional encoder's im2col/col2im backward matches finite differences", "[learn][gradient]") {
  for (const auto& w : {term_weights[0], term_weights[3]}) {
    nn::Rng rng(6);
    ConvEncoder<double> enc({.input = 7, .channels = {3, 4}, .kernel = 3, .stride = 2, .pad = 1, .hidden = {5}, .dim = 8}, rng);
    MotionProgressModel<ConvEncoder<double>> model(enc, 6, {.hidden = {9}}, rng);
    check_gradients(model, NegativeL2{}, w, 1e-5);  // many entries behind zero padding and ReLU are ~1e-7
  }
  nn::Rng rng(1);
  CHECK_THROWS_AS(ConvEncoder<double>({.input = 2, .channels = {4}, .kernel = 5, .stride = 1, .pad = 0}, rng), shape_error);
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

TEST_CASE("mpe_losses rejects mismatched batches and text rows", "[learn][gradient]") {
  nn::Mat<double> F(6, 3), M(6, 4), P(6, 4), text(3, 4), dF, dM, dP;
  F.setRandom(); M.setRandom(); P.setRandom(); text.setRandom();
  std::vector<TripletLabel> ok{{0, 1, true}, {2, 0, false}}, bad{{0, 5, true}, {2, 0, false}};
  CHECK_NOTHROW(mpe_losses(NegativeL2{}, F, M, P, text, ok, {}, dF, dM, dP));
  CHECK_THROWS_WITH(mpe_losses(NegativeL2{}, F, M, P, text, bad, {}, dF, dM, dP), Catch::Contains("text rows"));
  std::vector<TripletLabel> three{{0, 1, true}, {0, 1, true}, {0, 1, true}};
  CHECK_THROWS_AS(mpe_losses(NegativeL2{}, F, M, P, text, three, {}, dF, dM, dP), shape_error);
}
