// A seeded random source whose draws are identical on every platform (the standard distributions are not),
// and PyTorch's default initialisation of a Linear layer.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "victor/nn/parameter.hpp"

namespace victor::nn {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}
  // Uniform in [0, 1) from the top 53 bits of one draw.
  double uniform() { return double(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n); n > 0.
  std::uint64_t index(std::uint64_t n) { return std::uint64_t(uniform() * double(n)) % n; }
  // Standard normal (Box-Muller; one draw per call keeps the stream simple to reason about).
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  std::uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

// torch.nn.Linear.reset_parameters: kaiming_uniform_(a = sqrt(5)) on the weight, i.e. U(-1/sqrt(in), 1/sqrt(in)),
// and the bias from the same bound.
template <class T>
void fill_uniform(Mat<T>& m, double bound, Rng& rng) {
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = T(rng.uniform(-bound, bound));
}

}  // namespace victor::nn
