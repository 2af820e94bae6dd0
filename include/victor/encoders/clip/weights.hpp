// CLIP parameters in the checkpoint's [out, in] layout; `W` is the GEMM backend's prepared weight type
// (plain fp32 matrices for EigenGemm), so a new backend changes the storage but not these structs.
#pragma once

#include <utility>
#include <vector>

#include "victor/encoders/clip/config.hpp"
#include "victor/tensor.hpp"

namespace victor::clip {

// y = x W^T + b with W [out, in]; an empty bias means none (CLIP's patch embedding and projections).
template <class W = Matrix>
struct Linear {
  W weight;
  RowVector bias;
};

struct LayerNorm {
  RowVector weight;
  RowVector bias;
};

// One pre-LN residual attention block. `in_proj` stacks the q, k and v projections ([3 width, width]),
// as OpenAI's checkpoints do, so one GEMM computes all three.
template <class W = Matrix>
struct Block {
  LayerNorm ln_1;
  Linear<W> in_proj;
  Linear<W> out_proj;
  LayerNorm ln_2;
  Linear<W> fc;    // [4 width, width]
  Linear<W> proj;  // [width, 4 width]
};

template <class W = Matrix>
struct VisionWeights {
  VisionConfig config;
  Linear<W> patch_embedding;  // the conv [width, 3, patch, patch] flattened to [width, 3 patch^2], no bias
  RowVector class_embedding;  // [width]
  Matrix positions;           // [tokens, width]
  LayerNorm ln_pre;
  std::vector<Block<W>> blocks;
  LayerNorm ln_post;
  Linear<W> projection;  // [embed, width], no bias
};

template <class W = Matrix>
struct TextWeights {
  TextConfig config;
  Matrix token_embedding;  // [vocab, width]
  Matrix positions;        // [context, width]
  std::vector<Block<W>> blocks;
  LayerNorm ln_final;
  Linear<W> projection;  // [embed, width], no bias
};

template <class W = Matrix>
struct Weights {
  VisionWeights<W> vision;
  TextWeights<W> text;
  float logit_scale = 0.0f;  // log of the logit multiplier, as stored
};

// Zero-filled fp32 parameters of the right shapes, for a loader to fill.
inline LayerNorm zero_layer_norm(int width) { return {RowVector::Zero(width), RowVector::Zero(width)}; }

inline Linear<> zero_linear(int out, int in, bool bias = true) {
  return {Matrix::Zero(out, in), bias ? RowVector::Zero(out) : RowVector()};
}

inline Block<> zero_block(int width) {
  return {zero_layer_norm(width), zero_linear(3 * width, width), zero_linear(width, width),
          zero_layer_norm(width), zero_linear(4 * width, width), zero_linear(width, 4 * width)};
}

inline VisionWeights<> zero_weights(const VisionConfig& c) {
  validate(c);
  VisionWeights<> w;
  w.config = c;
  w.patch_embedding = zero_linear(c.width, 3 * c.patch * c.patch, false);
  w.class_embedding = RowVector::Zero(c.width);
  w.positions = Matrix::Zero(c.tokens(), c.width);
  w.ln_pre = zero_layer_norm(c.width);
  for (int i = 0; i < c.layers; ++i) w.blocks.push_back(zero_block(c.width));
  w.ln_post = zero_layer_norm(c.width);
  w.projection = zero_linear(c.embed, c.width, false);
  return w;
}

inline TextWeights<> zero_weights(const TextConfig& c) {
  validate(c);
  TextWeights<> w;
  w.config = c;
  w.token_embedding = Matrix::Zero(c.vocab, c.width);
  w.positions = Matrix::Zero(c.context, c.width);
  for (int i = 0; i < c.layers; ++i) w.blocks.push_back(zero_block(c.width));
  w.ln_final = zero_layer_norm(c.width);
  w.projection = zero_linear(c.embed, c.width, false);
  return w;
}

// Zero weights of the right shapes for `c`.
inline Weights<> zero_weights(const Config& c) { return {zero_weights(c.vision), zero_weights(c.text), 0.0f}; }

// Converts every GEMM weight with `prepare` (a backend's packing), moving the rest.
template <class F>
auto prepare_linear(Linear<>&& l, const F& prepare) {
  using W = decltype(prepare(std::move(l.weight)));
  return Linear<W>{prepare(std::move(l.weight)), std::move(l.bias)};
}

template <class F>
auto prepare_block(Block<>&& b, const F& prepare) {
  using W = decltype(prepare(Matrix()));
  return Block<W>{std::move(b.ln_1), prepare_linear(std::move(b.in_proj), prepare),
                  prepare_linear(std::move(b.out_proj), prepare), std::move(b.ln_2),
                  prepare_linear(std::move(b.fc), prepare), prepare_linear(std::move(b.proj), prepare)};
}

template <class F>
auto prepare_blocks(std::vector<Block<>>&& blocks, const F& prepare) {
  std::vector<decltype(prepare_block(Block<>(), prepare))> out;
  out.reserve(blocks.size());
  for (auto& b : blocks) out.push_back(prepare_block(std::move(b), prepare));
  return out;
}

template <class F>
auto prepare_weights(VisionWeights<>&& w, const F& prepare) {
  using W = decltype(prepare(Matrix()));
  return VisionWeights<W>{w.config,
                          prepare_linear(std::move(w.patch_embedding), prepare),
                          std::move(w.class_embedding),
                          std::move(w.positions),
                          std::move(w.ln_pre),
                          prepare_blocks(std::move(w.blocks), prepare),
                          std::move(w.ln_post),
                          prepare_linear(std::move(w.projection), prepare)};
}

template <class F>
auto prepare_weights(TextWeights<>&& w, const F& prepare) {
  using W = decltype(prepare(Matrix()));
  return TextWeights<W>{w.config,
                        std::move(w.token_embedding),
                        std::move(w.positions),
                        prepare_blocks(std::move(w.blocks), prepare),
                        std::move(w.ln_final),
                        prepare_linear(std::move(w.projection), prepare)};
}

}  // namespace victor::clip
