// nn building blocks: analytic backward vs finite differences, Adam vs PyTorch 1.13, checkpoints.
#include <fstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "gradient_check.hpp"
#include "victor/nn.hpp"

using namespace victor;

namespace {

// L = sum(w ⊙ mlp(x)) with fixed weights w, so every output gets a distinct upstream gradient.
double mlp_loss(const nn::Mlp<double>& mlp, const nn::Mat<double>& x, const nn::Mat<double>& w) {
  nn::MlpTape<double> tape;
  nn::Mat<double> y;
  mlp.forward(x, y, tape);
  return (y.array() * w.array()).sum();
}

}  // namespace

TEST_CASE("Mlp backward matches central differences for every activation", "[learn][nn]") {
  for (auto act : {nn::Activation::relu, nn::Activation::tanh, nn::Activation::gelu, nn::Activation::identity}) {
    nn::Rng rng(7);
    nn::Mlp<double> mlp({5, 8, 6, 3}, act, rng, act == nn::Activation::tanh);
    nn::Mat<double> x(4, 5), w(4, 3);
    nn::fill_uniform(x, 2.0, rng);
    nn::fill_uniform(w, 1.0, rng);
    nn::Parameters<double> params;
    mlp.collect(params, "net.");
    nn::zero_grad(params);
    nn::MlpTape<double> tape;
    nn::Mat<double> y, dx;
    mlp.forward(x, y, tape);
    mlp.backward(x, tape, w, &dx);
    CHECK(test::max_gradient_error(params, [&] { return mlp_loss(mlp, x, w); }) < 1e-4);

    // Input gradient too: perturb x directly.
    nn::Mat<double> xg = x;
    double worst = 0;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double h = 1e-6, s = xg.data()[i];
      xg.data()[i] = s + h;
      const double up = mlp_loss(mlp, xg, w);
      xg.data()[i] = s - h;
      const double down = mlp_loss(mlp, xg, w);
      xg.data()[i] = s;
      const double num = (up - down) / (2 * h);
      worst = std::max(worst, std::abs(num - dx.data()[i]) / std::max(std::abs(num) + std::abs(dx.data()[i]), 1e-7));
    }
    CHECK(worst < 1e-4);
  }
}

TEST_CASE("Linear keeps PyTorch's [out, in] layout, names and default init bound", "[learn][nn]") {
  nn::Rng rng(1);
  nn::Mlp<float> mlp({16, 4, 2}, nn::Activation::relu, rng);
  nn::Parameters<float> params;
  mlp.collect(params, "head.");
  REQUIRE(params.size() == 4);
  CHECK(params[0].name == "head.0.weight");
  CHECK(params[0].shape == std::vector<std::int64_t>{4, 16});
  CHECK(params[1].name == "head.0.bias");
  CHECK(params[1].shape == std::vector<std::int64_t>{4});
  CHECK(params[2].shape == std::vector<std::int64_t>{2, 4});
  CHECK(params[0].value->cwiseAbs().maxCoeff() <= 0.25f);  // 1/sqrt(16)
  CHECK(params[2].value->cwiseAbs().maxCoeff() <= 0.5f);   // 1/sqrt(4)
  nn::Rng again(1);
  nn::Mlp<float> same({16, 4, 2}, nn::Activation::relu, again);
  CHECK(same.layer(0).weight == mlp.layer(0).weight);
  CHECK_THROWS_AS(nn::Mlp<float>({16}, nn::Activation::relu, rng), shape_error);
  nn::Mat<float> bad(3, 15), y;
  nn::MlpTape<float> tape;
  CHECK_THROWS_AS(mlp.forward(bad, y, tape), shape_error);
}

TEST_CASE("Adam and AdamW follow torch.optim (PyTorch 1.13 fixture)", "[learn][nn]") {
  std::ifstream in(VICTOR_FIXTURES_DIR "/learn/adam.json");
  REQUIRE(in);
  const auto fx = nlohmann::json::parse(in);
  auto to_mat = [](const nlohmann::json& j) {
    nn::Mat<double> m(j.size(), j[0].size());
    for (std::size_t r = 0; r < j.size(); ++r)
      for (std::size_t c = 0; c < j[r].size(); ++c) m(r, c) = j[r][c].get<double>();
    return m;
  };
  for (const auto& c : fx["cases"]) {
    INFO(c["name"].get<std::string>());
    nn::Mat<double> theta = to_mat(fx["start"]), grad(2, 3);
    nn::Parameters<double> params{{"p", &theta, &grad, {2, 3}}};
    nn::Adam adam{.lr = c["lr"], .beta1 = c["beta1"], .beta2 = c["beta2"], .eps = c["eps"],
                  .weight_decay = c["weight_decay"], .decoupled = c["decoupled"]};
    auto state = adam.make_state(params);
    for (std::size_t t = 0; t < fx["grads"].size(); ++t) {
      grad = to_mat(fx["grads"][t]);
      adam.update(params, state);
      CHECK((theta - to_mat(c["after"][t])).cwiseAbs().maxCoeff() < 1e-12);
    }
    CHECK(state.step == 3);
  }
}

TEST_CASE("clip_grad_norm scales the joint norm down to the limit", "[learn][nn]") {
  nn::Mat<float> a(1, 2), ga(1, 2), b(1, 1), gb(1, 1);
  ga << 3, 0;
  gb << 4;
  nn::Parameters<float> params{{"a", &a, &ga, {2}}, {"b", &b, &gb, {1}}};
  CHECK(nn::clip_grad_norm(params, 1.0f) == Approx(5.0f));
  CHECK(std::sqrt(ga.squaredNorm() + gb.squaredNorm()) == Approx(1.0f).epsilon(1e-5));
  CHECK(nn::clip_grad_norm(params, 10.0f) == Approx(1.0f).epsilon(1e-5));
}

TEST_CASE("parameters and Adam state round-trip through safetensors and bad checkpoints are named", "[learn][nn]") {
  nn::Rng rng(3);
  nn::Mlp<float> mlp({6, 5, 2}, nn::Activation::gelu, rng);
  nn::Parameters<float> params;
  mlp.collect(params, "mlp.");
  nn::Adam adam;
  auto state = adam.make_state(params);
  for (auto& p : params) p.grad->setConstant(0.5f);
  adam.update(params, state);

  safetensors::Writer w;
  nn::write_parameters(w, params);
  nn::write_adam_state(w, params, state);
  const auto file = safetensors::from_bytes(w.to_bytes(), "ckpt");

  nn::Rng other(99);
  nn::Mlp<float> copy({6, 5, 2}, nn::Activation::gelu, other);
  nn::Parameters<float> copy_params;
  copy.collect(copy_params, "mlp.");
  nn::read_parameters(file, copy_params);
  CHECK(copy.layer(0).weight == mlp.layer(0).weight);
  CHECK(copy.layer(1).bias == mlp.layer(1).bias);
  const auto restored = nn::read_adam_state(file, copy_params);
  CHECK(restored.step == 1);
  CHECK(restored.m[2] == state.m[2]);
  CHECK(restored.v[3] == state.v[3]);

  nn::Mlp<float> wider({6, 7, 2}, nn::Activation::gelu, other);
  nn::Parameters<float> wider_params;
  wider.collect(wider_params, "mlp.");
  CHECK_THROWS_WITH(nn::read_parameters(file, wider_params), Catch::Contains("mlp.0.weight") && Catch::Contains("[7, 6]"));
  nn::Parameters<float> renamed;
  copy.collect(renamed, "head.");
  CHECK_THROWS_WITH(nn::read_parameters(file, renamed), Catch::Contains("missing tensor 'head.0.weight'"));
  auto bytes = w.to_bytes();
  bytes.resize(bytes.size() - 10);
  CHECK_THROWS_AS(safetensors::from_bytes(bytes, "truncated"), error);
}
