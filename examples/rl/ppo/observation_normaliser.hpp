// Observation normalisation as stable-baselines3's VecNormalize does it by default (norm_obs=True beside the
// norm_reward the paper names, Appendix E): each feature of the policy's input is shifted and scaled by a
// running mean and variance of that feature over every observation seen in training, then clipped.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "victor/nn.hpp"
#include "victor/reward/normalization.hpp"

namespace victor::rl {

class ObservationNormaliser {
 public:
  static constexpr double epsilon = 1e-8, clip = 10.0;  // VecNormalize's

  explicit ObservationNormaliser(int features) : stats_(static_cast<std::size_t>(features)) {}

  // Adds a batch of observations (a row each) to the running statistics.
  void update(const nn::Mat<float>& obs) {
    column_.resize(static_cast<std::size_t>(obs.rows()));
    for (Eigen::Index c = 0; c < obs.cols(); ++c) {
      for (Eigen::Index r = 0; r < obs.rows(); ++r) column_[static_cast<std::size_t>(r)] = obs(r, c);
      stats_[static_cast<std::size_t>(c)].update(column_);
    }
  }

  // out = clip((obs - mean) / sqrt(var + epsilon), -clip, clip), feature by feature.
  void apply(const nn::Mat<float>& obs, nn::Mat<float>& out) const {
    out.resize(obs.rows(), obs.cols());
    for (Eigen::Index c = 0; c < obs.cols(); ++c) {
      const auto& s = stats_[static_cast<std::size_t>(c)];
      const double scale = 1.0 / std::sqrt(s.var + epsilon);
      for (Eigen::Index r = 0; r < obs.rows(); ++r)
        out(r, c) = static_cast<float>(std::clamp((double(obs(r, c)) - s.mean) * scale, -clip, clip));
    }
  }

  const RunningMeanStd& feature(int c) const { return stats_.at(static_cast<std::size_t>(c)); }

 private:
  std::vector<RunningMeanStd> stats_;
  std::vector<double> column_;
};

}  // namespace victor::rl
