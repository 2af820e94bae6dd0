// RewardNormalization: scales rewards by a running estimate of the standard deviation of the
// discounted return, like stable-baselines3's VecNormalize(norm_reward=True) that the paper uses
// (Appendix E, Table 12). Statistics are shared by a batch's environments and survive resets.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "victor/reward/reward_wrapper.hpp"

namespace victor {

// Running mean and variance by the parallel (Chan et al.) update, as VecNormalize keeps them.
struct RunningMeanStd {
  double mean = 0.0;
  double var = 1.0;
  double count = 1e-4;

  void update(std::span<const double> xs) {
    if (xs.empty()) return;
    double m = 0.0;
    for (double x : xs) m += x;
    m /= double(xs.size());
    double v = 0.0;
    for (double x : xs) v += (x - m) * (x - m);
    v /= double(xs.size());
    const double n = double(xs.size()), total = count + n, delta = m - mean;
    const double m2 = var * count + v * n + delta * delta * count * n / total;
    mean += delta * n / total;
    var = m2 / total;
    count = total;
  }
};

struct RewardNormalization {
  float gamma = 0.99f;      // Table 12
  float epsilon = 1e-8f;
  float clip = 10.0f;
  bool update = true;       // false freezes the statistics, e.g. for evaluation

  struct state_type {
    std::vector<double> returns;  // discounted return of each environment's running episode
    std::vector<double> scratch;
    RunningMeanStd stats;
  };
  state_type make_state(std::size_t n) const { return {std::vector<double>(n, 0.0), std::vector<double>(n, 0.0), {}}; }
  void reset(state_type& s, std::size_t i) const { s.returns.at(i) = 0.0; }

  void apply(std::span<const Observation>, std::span<StepInfo> out, state_type& s) const {
    for (std::size_t i = 0; i < out.size(); ++i) s.scratch[i] = s.returns[i] = s.returns[i] * gamma + out[i].reward;
    if (update) s.stats.update(std::span<const double>(s.scratch.data(), out.size()));
    const double scale = 1.0 / std::sqrt(s.stats.var + epsilon);
    for (auto& info : out) info.reward = float(std::clamp(info.reward * scale, -double(clip), double(clip)));
  }
};

template <class Model>
using Normalized = RewardWrapper<Model, RewardNormalization>;

}  // namespace victor
