// Test helper: compares analytic parameter gradients with central finite differences in double precision.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "victor/nn/parameter.hpp"

namespace victor::test {

// Largest relative error |analytic - numeric| / max(|analytic| + |numeric|, floor) over every entry of every
// parameter. `loss` recomputes the loss from the current parameter values; the analytic gradients must be
// in the parameters' grad tensors already.
inline double max_gradient_error(const nn::Parameters<double>& params, const std::function<double()>& loss,
                                 double h = 1e-6, double floor = 1e-7, std::string* where = nullptr) {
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
      const double e = std::abs(analytic - numeric) / std::max(std::abs(analytic) + std::abs(numeric), floor);
      if (e > worst && where)
        *where = p.name + "[" + std::to_string(i) + "]: analytic " + std::to_string(analytic) + ", numeric " + std::to_string(numeric);
      worst = std::max(worst, e);
    }
  }
  return worst;
}

}  // namespace victor::test
