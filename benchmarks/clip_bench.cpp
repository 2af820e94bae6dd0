// Throughput of the reference CLIP ViT-B/32 towers (fp32, EigenGemm, all OpenMP threads) on weights from
// the synthetic formula; compare with scripts/bench_torch_clip.py at the same batch sizes.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "victor/encoders/clip/model.hpp"
#include "victor/encoders/clip/synthetic.hpp"

namespace {

using namespace victor;
using namespace victor::clip;

const Model<>& vit_b32_model() {
  static const Model<> model(synthetic_weights(vit_b32()));
  return model;
}

// Multiply-adds of one block over `t` tokens of width `w`: q/k/v, out, MLP projections and attention.
double block_macs(double t, double w, double heads) { return t * w * w * 12 + 2 * heads * t * t * (w / heads); }

double image_flops(const VisionConfig& c) {
  const double t = c.tokens(), patches = t - 1, w = c.width;
  return 2 * (patches * w * 3 * c.patch * c.patch + c.layers * block_macs(t, w, c.heads) + w * c.embed);
}

double text_flops(const TextConfig& c, double tokens) {
  return 2 * (c.layers * block_macs(tokens, c.width, c.heads) + double(c.width) * c.embed);
}

void set_counters(benchmark::State& state, double flops_per_item) {
  const auto items = double(state.iterations()) * double(state.range(0));
  state.SetItemsProcessed(std::int64_t(items));
  state.counters["GFLOP/s"] = benchmark::Counter(items * flops_per_item * 1e-9, benchmark::Counter::kIsRate);
}

void vit_b32_image(benchmark::State& state) {
  const auto& model = vit_b32_model();
  const Eigen::Index batch = state.range(0);
  std::vector<float> pixels(std::size_t(batch) * model.vision.pixels_per_image());
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = float(i % 255) / 127.5f - 1.0f;
  Workspace ws;
  Matrix out;
  for (auto _ : state) {
    model.vision.encode(pixels, batch, out, ws);
    benchmark::DoNotOptimize(out.data());
  }
  set_counters(state, image_flops(model.vision.config()));
}

// Texts of `tokens` tokens (end token last): 77 is the full context PyTorch always runs; a short prompt
// shows the causal-mask truncation of the text tower.
void text_batch(benchmark::State& state, int tokens) {
  const auto& model = vit_b32_model();
  const Eigen::Index batch = state.range(0), context = model.text.config().context;
  std::vector<std::int32_t> ids(std::size_t(batch * context), 0);
  for (Eigen::Index b = 0; b < batch; ++b) {
    ids[std::size_t(b * context)] = start_token;
    for (int t = 1; t + 1 < tokens; ++t) ids[std::size_t(b * context + t)] = std::int32_t(320 + 7 * t + b);
    ids[std::size_t(b * context + tokens - 1)] = end_token;
  }
  Workspace ws;
  Matrix out;
  for (auto _ : state) {
    model.text.encode(ids, batch, out, ws);
    benchmark::DoNotOptimize(out.data());
  }
  set_counters(state, text_flops(model.text.config(), tokens));
}

void vit_b32_text(benchmark::State& state) { text_batch(state, 77); }
void vit_b32_text_prompt7(benchmark::State& state) { text_batch(state, 7); }

}  // namespace

BENCHMARK(vit_b32_image)->ArgName("batch")->Arg(1)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(vit_b32_text)->ArgName("batch")->Arg(1)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(vit_b32_text_prompt7)->ArgName("batch")->Arg(1)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();
