// The victor-toyworld command: exit codes (2 usage, 1 unknown task or failure, 0 success) and its
// outputs (a readable dataset, PNG frames and a contact sheet).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>

#include "dataset.hpp"
#include "victor/io/image_io.hpp"

namespace fs = std::filesystem;

namespace {
int run(const std::string& args) {
  const std::string cmd = std::string(VICTOR_TOYWORLD_CLI) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
// The scratch directory of this process, removed when the tests end.
struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("victor-toyworld-cli-" + std::to_string(::getpid())), ec);
  }
} scratch_cleanup;

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("victor-toyworld-cli-" + std::to_string(::getpid())) / name;
}
}  // namespace

TEST_CASE("wrong arguments exit with 2, an unknown task with 1", "[toyworld][cli]") {
  CHECK(run("") == 2);
  CHECK(run("no-such-command") == 2);
  CHECK(run("--help") == 0);
  CHECK(run("render --help") == 0);
  CHECK(run("render --out " + scratch("r").string()) == 2);  // no --task
  CHECK(run("render --task 'open the drawer' --out") == 2);
  CHECK(run("render --task 'open the drawer' --out x --size big") == 2);
  CHECK(run("render --task 'open the drawer' --out x --frobnicate 1") == 2);
  CHECK(run("make-dataset --per-motion 3") == 2);  // no --out
  CHECK(run("make-dataset --out x --size 2") == 2);
  CHECK(run("render --task 'open the drawer' --motion 'pull the drawer out' --out x") == 2);
  CHECK(run("render --task 'open the fridge' --out " + scratch("r").string()) == 1);
  CHECK(run("render --motion 'yank the drawer' --out " + scratch("r").string()) == 1);
}

TEST_CASE("render writes the frames and a contact sheet", "[toyworld][cli]") {
  const fs::path out = scratch("render");
  REQUIRE(run("render --task 'open the drawer then open the light' --size 64 --out " + out.string()) == 0);
  const victor::Image sheet = victor::io::load_image(out / "contact_sheet.png");
  CHECK(sheet.width >= 64 * 2);
  const victor::Image first = victor::io::load_image(out / "frame_0000.png");
  CHECK((first.width == 64 && first.height == 64));
}

TEST_CASE("render shows one motion from a random start", "[toyworld][cli]") {
  const fs::path out = scratch("motion");
  REQUIRE(run("render --motion 'slide the box holder forward' --size 48 --seed 4 --out " + out.string()) == 0);
  CHECK(fs::exists(out / "contact_sheet.png"));
  CHECK(fs::exists(out / "frame_0001.png"));
}

TEST_CASE("make-dataset writes a dataset the reader opens", "[toyworld][cli]") {
  const fs::path out = scratch("data");
  REQUIRE(run("make-dataset --per-motion 2 --per-task 1 --arbitrary 2 --per-misordered 1 --size 32 --seed 3 --out " +
              out.string()) == 0);
  CHECK(fs::exists(out / "manifest.json"));
  const victor::toyworld::DatasetReader r(out, victor::toyworld::Split::train);
  CHECK(r.episode_count() > 0);
  CHECK(r.width() == 32);
}
