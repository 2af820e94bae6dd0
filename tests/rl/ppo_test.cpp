// Tests for PPO on the toy world: it learns "reach the blue block" from a dense ground-truth reward
// within a bounded budget, a seed reproduces a run exactly, evaluation reports every episode's end, and a trained
// policy acts on raw observations.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <set>
#include <vector>

#include "ppo/ppo.hpp"
#include "rewards/shaping.hpp"
#include "task_env.hpp"

namespace rl = victor::rl;
namespace tw = victor::toyworld;

namespace {

// Dense ground truth for reaching: phi = -distance(gripper, block), in units of the move step.
class DistanceReward final : public rl::RewardFunction {
 public:
  explicit DistanceReward(const rl::TaskEnv* const* env) : env_(env) {}
  bool needs_frames() const override { return false; }
  void begin(std::size_t n) override { last_.assign(n, 0.f); }
  void reset(std::size_t i, const victor::Observation&) override { last_[i] = phi(i); }
  void step(std::span<const victor::Observation> obs, std::span<float> reward, std::span<float> potential) override {
    for (std::size_t i = 0; i < obs.size(); ++i) {
      potential[i] = phi(i);
      reward[i] = potential[i] - last_[i];
      last_[i] = potential[i];
    }
  }

 private:
  float phi(std::size_t i) const {
    const tw::World& w = (*env_)->world(i);
    return float(-(w.block() - w.gripper()).norm() / tw::geom::step / 20);
  }
  const rl::TaskEnv* const* env_;
  std::vector<float> last_;
};

struct ReachRun {
  double success = 0;
  std::vector<double> curve, returns;
};

ReachRun train_reach(std::uint64_t seed, long steps, rl::PpoConfig config = {}) {
  const int reach = tw::task_index("reach the blue block");
  const rl::TaskEnv* current = nullptr;
  auto reward = std::make_shared<DistanceReward>(&current);
  rl::TaskEnv env({.task = reach, .envs = 8, .seed = seed}, reward);
  current = &env;
  config.steps_per_env = 64;
  config.minibatch = 256;
  rl::Ppo ppo(config, env.obs_dim(), env.actions(), seed);
  ReachRun run;
  ppo.train(env, steps, [&](const rl::PpoProgress& p) {
    run.curve.push_back(p.success_rate);
    run.returns.push_back(p.mean_raw_return);
  });
  rl::TaskEnv eval({.task = reach, .envs = 50, .seed = seed + 99}, std::make_shared<rl::SparseReward>());
  run.success = ppo.evaluate(eval, false);
  return run;
}

}  // namespace

TEST_CASE("PPO learns to reach the blue block from a dense reward", "[ppo]") {
  double best = 0;
  for (std::uint64_t seed = 1; seed <= 3 && best < 0.9; ++seed) best = std::max(best, train_reach(seed, 40000).success);
  CHECK(best >= 0.9);
}

TEST_CASE("a PPO run is reproduced exactly by its seed", "[ppo]") {
  const ReachRun a = train_reach(5, 2048), b = train_reach(5, 2048), c = train_reach(6, 2048);
  CHECK(a.curve == b.curve);
  CHECK(a.returns == b.returns);
  CHECK(a.success == b.success);
  CHECK(a.returns != c.returns);
}

TEST_CASE("an entropy schedule moves the bonus linearly and reaches the update", "[ppo]") {
  rl::PpoConfig constant{.entropy = 0.05}, falling = constant;
  falling.entropy_final = 0.01;
  const rl::Ppo fixed(constant, 4, 3, 1), scheduled(falling, 4, 3, 1);
  CHECK(fixed.entropy_at(0.7) == 0.05);
  CHECK(scheduled.entropy_at(0) == Approx(0.05));
  CHECK(scheduled.entropy_at(0.5) == Approx(0.03));
  CHECK(scheduled.entropy_at(1) == Approx(0.01));
  // A schedule that stays put trains exactly as the constant bonus; one that falls trains otherwise.
  rl::PpoConfig flat = constant;
  flat.entropy_final = constant.entropy;
  falling.entropy_final = 0.0;
  const ReachRun a = train_reach(5, 4096, constant), b = train_reach(5, 4096, flat), c = train_reach(5, 4096, falling);
  CHECK(a.returns == b.returns);
  CHECK(a.returns != c.returns);
}

TEST_CASE("an untrained policy rarely reaches the block by chance", "[ppo]") {
  // The bar above must be earned: a random policy is far below it within the same horizon.
  const ReachRun untrained = train_reach(7, 0);
  CHECK(untrained.success < 0.5);
}

TEST_CASE("evaluation reports the end of every environment's one episode, while its last step is readable", "[ppo]") {
  const int reach = tw::task_index("reach the blue block");
  rl::TaskEnv eval({.task = reach, .envs = 40, .horizon = 60, .seed = 3}, std::make_shared<rl::SparseReward>());
  rl::Ppo ppo(rl::PpoConfig{}, eval.obs_dim(), eval.actions(), 3);
  std::vector<int> ends(eval.size(), 0);
  double ended_successes = 0;
  const double success = ppo.evaluate(eval, false, [&](std::size_t i) {
    ++ends[i];
    ended_successes += eval.potentials()[i];  // the sparse potential: 1 on the step that succeeds, else 0
  });
  CHECK(ends == std::vector<int>(eval.size(), 1));
  CHECK(ended_successes / double(eval.size()) == Approx(success));
}

TEST_CASE("the observation normaliser keeps each feature's running mean and variance and clips", "[ppo]") {
  rl::ObservationNormaliser norm(2);
  victor::nn::Mat<float> a(3, 2), b(2, 2);
  a << 1, 10, 2, 10, 3, 10;
  b << 4, 10, 5, 10;
  norm.update(a);
  norm.update(b);
  // Over the pooled five rows (VecNormalize's prior, a count of 1e-4, moves them by about 1e-4): feature 0 has
  // mean 3 and population variance 2; feature 1 is constant.
  CHECK(norm.feature(0).mean == Approx(3).epsilon(1e-3));
  CHECK(norm.feature(0).var == Approx(2).epsilon(1e-3));
  CHECK(norm.feature(1).mean == Approx(10).epsilon(1e-3));
  CHECK(norm.feature(1).var < 1e-2);  // what is left of the prior's variance of 1 and mean of 0
  victor::nn::Mat<float> x(2, 2), out;
  x << 5, 10, -100, 10.5;
  norm.apply(x, out);
  CHECK(out(0, 0) == Approx((5 - norm.feature(0).mean) / std::sqrt(norm.feature(0).var + 1e-8)));
  CHECK(out(1, 0) == -10.f);  // clipped
  CHECK(std::abs(out(0, 1)) < 0.1f);  // the constant feature at its value reads near 0
  CHECK(out(1, 1) == 10.f);  // and off it, far outside its spread, is clipped
}

TEST_CASE("PPO on normalised observations learns to reach and trains otherwise than on raw ones", "[ppo]") {
  rl::PpoConfig normalised;
  normalised.normalise_observations = true;
  double best = 0;
  for (std::uint64_t seed = 1; seed <= 3 && best < 0.9; ++seed)
    best = std::max(best, train_reach(seed, 40000, normalised).success);
  CHECK(best >= 0.9);
  CHECK(train_reach(5, 2048, normalised).returns != train_reach(5, 2048).returns);
}

TEST_CASE("a policy acts on raw observations: greedy repeats itself and sampling spreads and another width is refused",
          "[ppo]") {
  const int reach = tw::task_index("reach the blue block");
  rl::PpoConfig config;
  config.normalise_observations = true;  // act reads through the normaliser, as training does
  config.steps_per_env = 64;
  rl::TaskEnv env({.task = reach, .envs = 8, .seed = 4}, std::make_shared<rl::SparseReward>());
  rl::Ppo ppo(config, env.obs_dim(), env.actions(), 4);
  ppo.train(env, 512);  // one update
  victor::nn::Mat<float> obs;
  env.reset(obs);
  const victor::nn::Mat<float> same = obs.row(0).replicate(64, 1);
  std::vector<int> greedy, again, sampled;
  ppo.act(same, true, greedy);
  ppo.act(same, true, again);
  REQUIRE(greedy.size() == 64);
  CHECK(greedy == again);
  CHECK(std::set<int>(greedy.begin(), greedy.end()).size() == 1);
  ppo.act(same, false, sampled);
  REQUIRE(sampled.size() == 64);
  CHECK(std::set<int>(sampled.begin(), sampled.end()).size() > 1);  // a young policy is near uniform
  for (int a : sampled) CHECK((a >= 0 && a < env.actions()));
  const victor::nn::Mat<float> wide = victor::nn::Mat<float>::Zero(2, env.obs_dim() + 1);
  CHECK_THROWS_WITH(ppo.act(wide, true, greedy),
                    Catch::Contains("observations have " + std::to_string(env.obs_dim() + 1) +
                                    " features, the policy reads " + std::to_string(env.obs_dim())));
}
