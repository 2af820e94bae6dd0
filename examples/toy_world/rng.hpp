// A small deterministic generator (SplitMix64) whose streams are identical on every platform,
// unlike the standard distributions.
#pragma once

#include <cmath>
#include <cstdint>

namespace victor::toyworld {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  int below(int n) { return int(uniform() * n); }
  double normal(double sigma) {  // Box-Muller
    const double u = 1.0 - uniform(), v = uniform();
    return sigma * std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
  }
  // A seed for an independent stream, derived from this one and a label.
  static std::uint64_t derive(std::uint64_t seed, std::uint64_t label) {
    Rng r(seed ^ (label * 0xd1342543de82ef95ull));
    return r.next();
  }

 private:
  std::uint64_t state_;
};

}  // namespace victor::toyworld
