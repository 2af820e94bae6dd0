// A cheap, deterministic, frozen text encoder for tests and the toy world: hashed word, word-bigram and
// whole-string features, each mapped to a fixed pseudo-random Gaussian direction, summed, L2-normalised
// and scaled. Satisfies TextEncoder; strings sharing words get similar embeddings, as with CLIP.
#pragma once

#include <cctype>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "victor/error.hpp"
#include "victor/tensor.hpp"

namespace victor {

struct HashTextEncoder {
  std::size_t width = 64;      // embedding width
  float scale = 8;             // the norm of every embedding
  float word_weight = 1;       // unigram features
  float bigram_weight = 1;     // adjacent-word features
  float sentence_weight = 2;   // one feature for the whole normalised string: distinct strings stay apart
  std::uint64_t seed = 0x5EEDu;

  std::size_t dim() const { return width; }

  void encode(std::span<const std::string> texts, Matrix& out) const {
    if (width == 0) throw shape_error("HashTextEncoder: width must be positive");
    out.resize(Eigen::Index(texts.size()), Eigen::Index(width));
    for (std::size_t i = 0; i < texts.size(); ++i) encode_one(texts[i], out.row(Eigen::Index(i)));
  }

 private:
  static std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
  }
  static std::uint64_t hash(std::string_view s, std::uint64_t h) {  // FNV-1a, then mixed
    for (unsigned char c : s) h = (h ^ c) * 0x100000001B3ull;
    return mix(h);
  }
  // Adds weight · g(feature) where g's entries are standard normals drawn from a counter-based hash.
  void add_feature(std::uint64_t feature, float weight, Eigen::Ref<RowVector> row) const {
    for (std::size_t c = 0; c < width; c += 2) {
      const std::uint64_t a = mix(feature ^ mix(seed + c)), b = mix(a);
      const double u1 = (double(a >> 11) + 1.0) * 0x1.0p-53, u2 = double(b >> 11) * 0x1.0p-53;
      const double r = std::sqrt(-2.0 * std::log(u1));
      row(Eigen::Index(c)) += weight * float(r * std::cos(6.283185307179586 * u2));
      if (c + 1 < width) row(Eigen::Index(c + 1)) += weight * float(r * std::sin(6.283185307179586 * u2));
    }
  }

  void encode_one(const std::string& text, Eigen::Ref<RowVector> row) const {
    std::vector<std::string> words;
    std::string word;
    for (unsigned char c : text) {
      if (std::isalnum(c)) word += char(std::tolower(c));
      else if (!word.empty()) words.push_back(std::move(word)), word.clear();
    }
    if (!word.empty()) words.push_back(std::move(word));
    row.setZero();
    std::string sentence;
    for (std::size_t i = 0; i < words.size(); ++i) {
      add_feature(hash(words[i], 1), word_weight, row);
      if (i + 1 < words.size()) add_feature(hash(words[i] + ' ' + words[i + 1], 2), bigram_weight, row);
      sentence += (i ? " " : "") + words[i];
    }
    add_feature(hash(sentence, 3), sentence_weight, row);  // also gives "" a well-defined direction
    row *= scale / row.norm();
  }
};

}  // namespace victor
