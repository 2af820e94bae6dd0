// Throughput of CLIP's input side: BPE tokenisation (texts/s, real vocabulary) and Pillow-exact image
// preprocessing (images/s) for camera-frame sizes.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "victor/encoders/clip/preprocess.hpp"
#include "victor/encoders/clip/tokenizer.hpp"

namespace {

// ../shared/clip beside the source tree, or $VICTOR_CLIP_VOCAB.
std::filesystem::path vocabulary_path() {
  if (const char* env = std::getenv("VICTOR_CLIP_VOCAB")) return env;
  return std::filesystem::path(__FILE__).parent_path() / ".." / ".." / "shared" / "clip" / "bpe_simple_vocab_16e6.txt.gz";
}

const std::vector<std::string> instructions = {
    "pick up the red block and place it in the bowl", "open the top drawer, then close it",
    "push the green button twice", "move the robot arm to the left of the blue cup",
    "Ελληνικά γράμματα και café résumé", "日本語のテキスト 😀 and &amp; entities"};

void clip_tokenize(benchmark::State& state) {
  if (!std::filesystem::exists(vocabulary_path())) {
    state.SkipWithError("CLIP vocabulary not found (set VICTOR_CLIP_VOCAB)");
    return;
  }
  static const victor::clip::Tokenizer tokenizer = victor::clip::Tokenizer::from_file(vocabulary_path());
  std::size_t tokens = 0;
  for (auto _ : state)
    for (const auto& text : instructions) {
      const auto ids = tokenizer.tokenize(text);
      tokens += ids.size();
      benchmark::DoNotOptimize(ids.data());
    }
  state.SetItemsProcessed(std::int64_t(state.iterations() * instructions.size()));
  benchmark::DoNotOptimize(tokens);
}
BENCHMARK(clip_tokenize);

void clip_vocabulary_load(benchmark::State& state) {
  if (!std::filesystem::exists(vocabulary_path())) {
    state.SkipWithError("CLIP vocabulary not found (set VICTOR_CLIP_VOCAB)");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(victor::clip::Tokenizer::from_file(vocabulary_path()).end_id());
}
BENCHMARK(clip_vocabulary_load)->Unit(benchmark::kMillisecond);

void clip_preprocess(benchmark::State& state) {
  const int w = int(state.range(0)), h = int(state.range(1));
  victor::Image frame(w, h, 3);
  for (std::size_t i = 0; i < frame.pixels.size(); ++i) frame.pixels[i] = std::uint8_t((i * 2654435761u) >> 13);
  const victor::clip::Preprocessor pre;
  victor::clip::PreprocessScratch scratch;
  std::vector<float> out(pre.output_size());
  for (auto _ : state) {
    pre(frame.view(), out, scratch);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * std::int64_t(frame.pixels.size()));
}
BENCHMARK(clip_preprocess)->ArgNames({"w", "h"})->Args({224, 224})->Args({640, 480})->Args({1280, 720})->Args({1920, 1080});

}  // namespace
