// victor-toyworld render: PNG frames of the expert performing a task, and a labelled contact sheet.
#include <cstdio>

#include "args.hpp"
#include "commands.hpp"
#include "contact_sheet.hpp"
#include "tasks.hpp"

namespace {

int run(const std::vector<std::string>& argv) {
  using namespace victor::toyworld;
  const cli::Args a(argv, {"--task", "--out", "--size", "--seed"});
  const std::string name = a.required("--task"), out = a.required("--out");
  const int size = a.number("--size", 224, 16, 1024);
  const auto seed = a.number<std::uint64_t>("--seed", 0, 0, UINT64_MAX);
  const int t = task_index(name);  // unknown task: victor::schema_error naming the known ones (exit 1)
  const Rollout r = run_task(t, seed);
  const Renderer renderer(size, size);
  const std::size_t n = write_rollout_pngs(r, renderer, name, out);
  std::printf("%zu frames and contact_sheet.png written to %s (%s)\n", n, out.c_str(),
              r.success ? "task succeeded" : "task NOT successful");
  return r.success ? 0 : 1;
}

}  // namespace

VICTOR_TOYWORLD_COMMAND(render, {"render", "PNG frames and a contact sheet of the expert doing a task",
                                 "--task \"TASK\" --out DIR [--size 224] [--seed S]", run});
