// Test helper: compares analytic parameter gradients with central finite differences in double precision.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>

#include "victor/nn/parameter.hpp"

namespace victor::test {

// Largest relative error |analytic - numeric| / max(|analytic| + |numeric|, floor) over every entry of every
// parameter. `loss` recomputes the loss from the current parameter values; the analytic gradients must be
// in the parameters' grad tensors already.
inline double max_gradient_error(const nn::Parameters<double>& params, const std::function<double()>& loss,
                                 double h = 1e-6, double floor = 1e-7) {
  double worst = 0;
  for (const auto& p : params) {
    for (Eigen::Index i = 0; i < p.value->size(); ++i) {
      double& x = p.value->data()[i];
      const double saved = x;
      x = saved + h;
      const double up = loss();
      x = saved - h;
      const double down = loss();
      x = saved;
      const double numeric = (up - down) / (2 * h);
      const double analytic = p.grad->data()[i];
      worst = std::max(worst, std::abs(analytic - numeric) / std::max(std::abs(analytic) + std::abs(numeric), floor));
    }
  }
  return worst;
}

}  // namespace victor::test
