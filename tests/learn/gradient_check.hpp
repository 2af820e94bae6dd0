// Test helper: compares analytic parameter gradients with central finite differences in double precision.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "victor/nn/parameter.hpp"

namespace victor::test {

// Largest relative error |analytic - numeric| / max(|analytic| + |numeric|, floor) over every entry of every
// parameter. `loss` recomputes the loss from the current parameter values; the analytic gradients must be
// in the parameters' grad tensors already. The floor is raised to 1e4 times the rounding noise of the
// central difference (eps |L| / h), so entries too small to measure are judged absolutely, whatever
// the compiler's floating-point contraction (FMA with -march=native) does to the last bits.
inline double max_gradient_error(const nn::Parameters<double>& params, const std::function<double()>& loss,
                                 double h = 1e-5, double floor = 1e-7, std::string* where = nullptr) {
  floor = std::max(floor, 1e4 * std::numeric_limits<double>::epsilon() * std::abs(loss()) / h);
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
