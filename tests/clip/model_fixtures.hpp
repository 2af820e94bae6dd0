// Reads the PyTorch reference fixtures written by scripts/fixtures_clip_model.py (tests/fixtures/clip/model/).
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "victor/encoders/clip/synthetic.hpp"
#include "victor/tensor.hpp"

namespace clip_fixtures {

inline std::string path(const std::string& file) { return std::string(VICTOR_FIXTURES_DIR) + "/clip/model/" + file; }

inline nlohmann::json read_json(const std::string& file) {
  std::ifstream in(path(file));
  if (!in) throw std::runtime_error("missing fixture " + path(file) + ": run scripts/fixtures_clip_model.py");
  return nlohmann::json::parse(in);
}

// Floats stored as the shortest decimal of a float32 parse back to the same float.
inline std::vector<float> floats(const nlohmann::json& j) {
  std::vector<float> out;
  for (const auto& v : j) out.push_back(float(v.get<double>()));
  return out;
}

inline victor::Matrix matrix(const nlohmann::json& j, Eigen::Index rows) {
  const auto v = floats(j);
  return Eigen::Map<const victor::Matrix>(v.data(), rows, Eigen::Index(v.size()) / rows);
}

inline std::vector<std::int32_t> ids(const nlohmann::json& j) {
  std::vector<std::int32_t> out;
  for (const auto& row : j)
    for (const auto& v : row) out.push_back(v.get<std::int32_t>());
  return out;
}

inline victor::clip::Config config(const nlohmann::json& j) {
  victor::clip::Config c;
  const auto& v = j["vision"];
  c.vision = {v["width"], v["layers"], v["heads"], v["patch"], v["image"], v["embed"]};
  const auto& t = j["text"];
  c.text = {t["width"], t["layers"], t["heads"], t["context"], t["vocab"], t["embed"]};
  return c;
}

// The script's synthetic_pixels: 2 * uniform('pixels', n).
inline std::vector<float> synthetic_pixels(std::size_t n) {
  const std::uint64_t seed = victor::clip::fnv1a64("pixels");
  std::vector<float> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = float(2.0 * (double(victor::clip::splitmix64(seed + i) >> 40) * 0x1p-23 - 1.0));
  return out;
}

// The error norm of every exactness test: max |a - b| / max |b| over the whole matrix.
inline double relative_error(const victor::Matrix& a, const victor::Matrix& b) {
  return double((a - b).cwiseAbs().maxCoeff()) / double(b.cwiseAbs().maxCoeff());
}

}  // namespace clip_fixtures
