// Deterministic CLIP weights from a counter-based hash of (tensor name, element index), computed the same
// way by scripts/fixtures_clip_model.py, so full-size models are compared with PyTorch without committing them.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "victor/encoders/clip/loader.hpp"
#include "victor/encoders/clip/weights.hpp"

namespace victor::clip {

inline std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

inline std::uint64_t splitmix64(std::uint64_t x) {
  std::uint64_t z = x + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Element `index` of tensor `name` (OpenAI naming and layout): offset + scale * v with v uniform in [-1, 1)
// on a 2^-23 grid. Every product is exact in double, so the one rounding to float matches numpy's.
inline float synthetic_value(std::string_view name, const Shape& shape, std::uint64_t seed, std::uint64_t index) {
  if (name == "logit_scale") return 2.6592600345611572f;  // log(1 / 0.07), CLIP's initial value
  const double v = double(splitmix64(seed + index) >> 40) * 0x1p-23 - 1.0;
  const bool bias = name.ends_with("bias");
  if (name.find("ln_") != std::string_view::npos) return bias ? float(v / 8) : float(1.0 + v / 4);
  if (bias || name.ends_with("embedding") || name == "token_embedding.weight") return float(v / 32);
  // Linear and conv weights: std ~ 1/sqrt(3 fan_in); OpenAI's projections are stored [in, out].
  std::uint64_t fan_in = 1;
  for (std::size_t i = 1; i < shape.size(); ++i) fan_in *= std::uint64_t(shape[i]);
  if (name == "visual.proj" || name == "text_projection") fan_in = std::uint64_t(shape[0]);
  return float(v * double(float(1.0 / std::sqrt(double(fan_in)))));
}

// A full model of configuration `c` filled by the formula (the script's `synthetic_state_dict`).
inline Weights<> synthetic_weights(const Config& c) {
  Weights<> w = zero_weights(c);
  std::vector<float> staged;
  for (const Binding& b : bindings(Naming::openai, w)) {
    std::size_t n = 1;
    for (auto d : b.shape) n *= std::size_t(d);
    staged.resize(n);
    const std::uint64_t seed = fnv1a64(b.name);
    const auto count = std::int64_t(n);
#pragma omp parallel for if (count > 100000)
    for (std::int64_t i = 0; i < count; ++i) staged[std::size_t(i)] = synthetic_value(b.name, b.shape, seed, std::uint64_t(i));
    if (b.transposed)
      Eigen::Map<Matrix>(b.destination, b.shape[1], b.shape[0]) =
          Eigen::Map<const Matrix>(staged.data(), b.shape[0], b.shape[1]).transpose();
    else
      std::copy(staged.begin(), staged.end(), b.destination);
  }
  return w;
}

}  // namespace victor::clip
