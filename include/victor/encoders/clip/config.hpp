// CLIP architecture hyper-parameters of the two towers (Radford et al. 2021), read from checkpoint shapes
// by the loader; vit_b32() is `openai/clip-vit-base-patch32`, the backbone of the paper's MPE (Tables 9, 11).
#pragma once

#include <string>

#include "victor/error.hpp"

namespace victor::clip {

// LayerNorm epsilon of every CLIP LayerNorm (PyTorch's default).
inline constexpr float layer_norm_eps = 1e-5f;

// CLIP's start-of-text and end-of-text token ids in the OpenAI vocabulary.
inline constexpr int start_token = 49406;
inline constexpr int end_token = 49407;

struct VisionConfig {
  int width = 768;
  int layers = 12;
  int heads = 12;
  int patch = 32;
  int image = 224;
  int embed = 512;  // output (projection) width

  int grid() const { return image / patch; }
  int tokens() const { return grid() * grid() + 1; }  // patches plus the class token
};

struct TextConfig {
  int width = 512;
  int layers = 12;
  int heads = 8;
  int context = 77;
  int vocab = 49408;
  int embed = 512;
};

struct Config {
  VisionConfig vision;
  TextConfig text;
};

inline Config vit_b32() { return {}; }

// Throws if the numbers cannot describe a CLIP model (e.g. heads that do not divide the width).
inline void validate(const VisionConfig& c) {
  if (c.width <= 0 || c.layers <= 0 || c.heads <= 0 || c.patch <= 0 || c.image <= 0 || c.embed <= 0)
    throw shape_error("clip vision config: width, layers, heads, patch, image and embed must be positive");
  if (c.width % c.heads != 0)
    throw shape_error("clip vision config: " + std::to_string(c.heads) + " heads do not divide width " +
                      std::to_string(c.width));
  if (c.image % c.patch != 0)
    throw shape_error("clip vision config: patch " + std::to_string(c.patch) + " does not divide image size " +
                      std::to_string(c.image));
}

inline void validate(const TextConfig& c) {
  if (c.width <= 0 || c.layers <= 0 || c.heads <= 0 || c.context <= 0 || c.vocab <= 0 || c.embed <= 0)
    throw shape_error("clip text config: width, layers, heads, context, vocab and embed must be positive");
  if (c.width % c.heads != 0)
    throw shape_error("clip text config: " + std::to_string(c.heads) + " heads do not divide width " +
                      std::to_string(c.width));
}

}  // namespace victor::clip
