// Reward normalisation as stable-baselines3's VecNormalize does it (Table 12 "reward normalisation"):
// rewards are divided by the running std of each environment's discounted return, then clipped.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace victor::rl {

class ReturnNormaliser {
 public:
  ReturnNormaliser(std::size_t envs, double gamma, double clip = 10, double eps = 1e-8)
      : returns_(envs, 0.0), gamma_(gamma), clip_(clip), eps_(eps) {}

  // Updates the return statistics with this step's raw rewards, rewrites them normalised, and
  // restarts the return of every environment whose episode ended.
  void normalise(std::span<float> rewards, std::span<const std::uint8_t> done) {
    // Parallel-batch update of the running mean and variance (Chan et al.), as RunningMeanStd.
    double batch_mean = 0, batch_m2 = 0;
    for (std::size_t i = 0; i < rewards.size(); ++i) {
      returns_[i] = returns_[i] * gamma_ + rewards[i];
      batch_mean += returns_[i];
    }
    const double n = static_cast<double>(rewards.size());
    batch_mean /= n;
    for (std::size_t i = 0; i < rewards.size(); ++i) batch_m2 += (returns_[i] - batch_mean) * (returns_[i] - batch_mean);
    const double delta = batch_mean - mean_, total = count_ + n;
    mean_ += delta * n / total;
    var_ = (var_ * count_ + batch_m2 + delta * delta * count_ * n / total) / total;
    count_ = total;
    const double scale = 1.0 / std::sqrt(var_ + eps_);
    for (std::size_t i = 0; i < rewards.size(); ++i) {
      rewards[i] = static_cast<float>(std::clamp(rewards[i] * scale, -clip_, clip_));
      if (done[i]) returns_[i] = 0;
    }
  }

  double return_variance() const { return var_; }

 private:
  std::vector<double> returns_;
  double gamma_, clip_, eps_;
  double mean_ = 0, var_ = 1, count_ = 1e-4;
};

}  // namespace victor::rl
