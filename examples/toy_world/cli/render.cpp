// victor-toyworld render: PNG frames of the expert performing a task (or one motion from a random
// valid start), and a labelled contact sheet.
#include <cstdio>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "contact_sheet.hpp"
#include "tasks.hpp"

namespace {

int run(const std::vector<std::string>& argv) {
  using namespace victor::toyworld;
  const cli::Args a(argv, {"--task", "--motion", "--out", "--size", "--views", "--seed"});
  const auto task_name = a.get("--task"), motion_name = a.get("--motion");
  if (task_name.has_value() == motion_name.has_value()) throw cli::usage_error("give exactly one of --task and --motion");
  const std::string out = a.required("--out");
  const int size = a.number("--size", 224, 16, 1024);
  const int views = a.number("--views", 1, 1, Renderer::max_views);
  const auto seed = a.number<std::uint64_t>("--seed", 0, 0, UINT64_MAX);
  Rollout r;
  if (task_name) {
    r = run_task(task_index(*task_name), seed);  // unknown task: victor::schema_error naming the known ones (exit 1)
  } else {
    const auto m = find_motion(*motion_name);
    if (!m) {
      std::string known;
      for (auto d : motion_descriptions) known += "\n  " + std::string(d);
      throw victor::schema_error("unknown motion \"" + *motion_name + "\"; known motions:" + known);
    }
    r = run_motion(random_start(*m, seed), *m, seed);
  }
  const Renderer renderer(size, size, views);
  const std::size_t n = write_rollout_pngs(r, renderer, task_name ? *task_name : *motion_name, out);
  std::printf("%zu frames and contact_sheet.png written to %s (%s)\n", n, out.c_str(),
              r.success ? "succeeded" : "NOT successful");
  return r.success ? 0 : 1;
}

}  // namespace

VICTOR_TOYWORLD_COMMAND(render, {"render", "PNG frames and a contact sheet of the expert doing a task or a motion",
                                 "(--task \"TASK\" | --motion \"MOTION\") --out DIR [--size 224] [--views 1|2] "
                                 "[--seed S]",
                                 run});
