// The MLP actor-critic of PPO for discrete actions (Table 12's MlpPolicy): separate tanh MLPs for
// the action logits and the state value, built from victor::nn, with the categorical maths.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "victor/nn.hpp"

namespace victor::rl {

using nn::Mat;

struct ActorCriticShape {
  int obs_dim = 0;
  int actions = 0;
  std::vector<int> hidden = {64, 64};
};

class ActorCritic {
 public:
  ActorCritic(const ActorCriticShape& shape, nn::Rng& rng)
      : actor_(widths(shape, shape.actions), nn::Activation::tanh, rng),
        critic_(widths(shape, 1), nn::Activation::tanh, rng) {
    // Small last-layer weights start the policy near uniform (as SB3's orthogonal gain 0.01 does).
    actor_.layer(actor_.depth() - 1).weight *= 0.01f;
    actor_.layer(actor_.depth() - 1).bias.setZero();
  }
  ActorCritic(const ActorCritic&) = delete;  // `parameters()` points into the networks
  ActorCritic& operator=(const ActorCritic&) = delete;

  int actions() const { return actor_.out(); }
  int obs_dim() const { return actor_.in(); }

  // Scratch of one forward/backward pass; one per thread.
  struct Tape {
    nn::MlpTape<float> actor, critic;
    Mat<float> logits, values;
  };

  void forward(const Mat<float>& obs, Tape& t) const {
    actor_.forward(obs, t.logits, t.actor);
    critic_.forward(obs, t.values, t.critic);
  }
  // Accumulates parameter gradients from dL/dlogits and dL/dvalues of the forward pass on `obs`.
  void backward(const Mat<float>& obs, Tape& t, const Mat<float>& dlogits, const Mat<float>& dvalues) {
    actor_.backward(obs, t.actor, dlogits, nullptr);
    critic_.backward(obs, t.critic, dvalues, nullptr);
  }

  nn::Parameters<float> parameters() {
    nn::Parameters<float> p;
    actor_.collect(p, "actor.");
    critic_.collect(p, "critic.");
    return p;
  }

 private:
  static std::vector<int> widths(const ActorCriticShape& s, int out) {
    std::vector<int> w{s.obs_dim};
    w.insert(w.end(), s.hidden.begin(), s.hidden.end());
    w.push_back(out);
    return w;
  }

  nn::Mlp<float> actor_, critic_;
};

// Row-wise softmax of logits into probabilities and log-probabilities (stable: max subtracted).
inline void log_softmax(const Mat<float>& logits, Mat<float>& probs, Mat<float>& log_probs) {
  log_probs = logits.colwise() - logits.rowwise().maxCoeff();
  const Eigen::VectorXf lse = log_probs.array().exp().rowwise().sum().log().matrix();
  log_probs.colwise() -= lse;
  probs = log_probs.array().exp();
}

// Samples an action from one row of probabilities with a uniform draw u in [0, 1).
inline int sample_categorical(const float* probs, int n, double u) {
  double c = 0;
  for (int a = 0; a < n; ++a) {
    c += probs[a];
    if (u < c) return a;
  }
  return n - 1;
}

}  // namespace victor::rl
