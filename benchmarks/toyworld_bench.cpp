// Toy-world throughput: renderer frames per second at the encoders' sizes (64x64, 224x224), of one camera view
// or two stacked (the rl example's --views 2), one core, and world steps per second for the policies' loop.
#include <benchmark/benchmark.h>

#include <vector>

#include "experts.hpp"
#include "render.hpp"

namespace {

using namespace victor::toyworld;

// Frames of an expert doing a long task, so that every object is drawn in every state.
const std::vector<World>& scene() {
  static const std::vector<World> frames =
      run_task(task_index("open the box then open the light then open the drawer then reach the blue block"), 1).frames;
  return frames;
}

void BM_toyworld_render(benchmark::State& state) {
  const int size = int(state.range(0));
  const Renderer renderer(size, size, int(state.range(1)));
  std::vector<std::uint8_t> pixels(renderer.frame_bytes());
  const auto& frames = scene();
  std::size_t i = 0;
  for (auto _ : state) {
    renderer.render(frames[i], pixels);
    benchmark::DoNotOptimize(pixels.data());
    i = (i + 1) % frames.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("frames");
}
BENCHMARK(BM_toyworld_render)->ArgsProduct({{64, 224}, {1, 2}})->ArgNames({"size", "views"});

void BM_toyworld_step(benchmark::State& state) {
  World w;
  w.reset(task(0).initial, 3);
  std::array<float, sv::size> v{};
  int a = 0;
  for (auto _ : state) {
    w.step(Action(a));
    w.state_vector(v);
    benchmark::DoNotOptimize(v.data());
    a = (a + 1) % action_count;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_toyworld_step);

}  // namespace
