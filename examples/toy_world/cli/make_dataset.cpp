// victor-toyworld make-dataset: writes the motion, arbitrary, task and misordered videos (DATASET.md).
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "args.hpp"
#include "commands.hpp"
#include "dataset_writer.hpp"
#include "render.hpp"

namespace {

int run(const std::vector<std::string>& argv) {
  using namespace victor::toyworld;
  const cli::Args a(argv, {"--out", "--per-motion", "--per-task", "--arbitrary", "--per-misordered", "--size", "--seed",
                           "--task-frames", "--views"});
  DatasetConfig c;
  const std::string out = a.required("--out");
  c.per_motion = a.number("--per-motion", c.per_motion, 0, 100000);
  c.per_task = a.number("--per-task", c.per_task, 0, 100000);
  c.arbitrary = a.number("--arbitrary", c.arbitrary, -1, 1000000);
  c.per_misordered = a.number("--per-misordered", c.per_misordered, 0, 100000);
  c.size = a.number("--size", c.size, 8, 1024);
  c.views = a.number("--views", c.views, 1, Renderer::max_views);
  c.task_frames = a.number("--task-frames", c.task_frames, 2, 100000);
  c.seed = a.number<std::uint64_t>("--seed", 0, 0, UINT64_MAX);

  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const bool tty = ::isatty(2);
  const DatasetSummary s = make_dataset(c, out, [&](std::size_t done, std::size_t total) {
    if (tty && (done % 25 == 0 || done == total))
      std::fprintf(stderr, "\rmake-dataset: %zu/%zu episodes, %.1f s", done, total, seconds());
  });
  if (tty) std::fputc('\n', stderr);
  std::printf("{\"out\": \"%s\", \"seconds\": %.2f, \"size\": %d, \"views\": %d,\n", out.c_str(), seconds(), c.size,
              c.views);
  for (int i = 0; i < 2; ++i)
    std::printf(" \"%s\": {\"episodes\": %zu, \"frames\": %zu, \"bytes\": %ju}%s\n", i ? "validation" : "train",
                s.episodes[i], s.frames[i], s.bytes[i], i ? "}" : ",");
  return 0;
}

}  // namespace

VICTOR_TOYWORLD_COMMAND(make_dataset, {"make-dataset", "write motion, arbitrary, task and misordered videos",
                                       "--out DIR [--per-motion 150] [--per-task 150] [--arbitrary N] "
                                       "[--per-misordered 20] [--size 64] [--views 1|2] [--task-frames 20] [--seed S]",
                                       run});
