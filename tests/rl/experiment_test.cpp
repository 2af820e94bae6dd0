// Tests for `victor-toyworld experiment` and its pieces: a tiny configuration runs end to end and
// writes results.json in the documented shape, the tables and valid, non-trivial PNG figures; the zoo
// keeps the best of several MPE candidates; bad command lines give exit code 2, an unknown task or
// reward exit code 1.
#include <catch2/catch.hpp>

#include <stb/stb_image.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "experiment.hpp"
#include "report.hpp"
#include "task_env.hpp"

namespace fs = std::filesystem;
namespace rl = victor::rl;
namespace tw = victor::toyworld;

namespace {

int run_command(const std::string& args) {
  const std::string cmd = std::string(VICTOR_TOYWORLD_CLI) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Decodes a PNG; returns the share of pixels that are not background white (0 when it does not decode).
double ink_share(const fs::path& png, int& w, int& h) {
  int channels = 0;
  unsigned char* p = stbi_load(png.string().c_str(), &w, &h, &channels, 3);
  if (!p) return 0;
  std::size_t ink = 0;
  for (int i = 0; i < w * h; ++i) ink += p[3 * i] < 200 || p[3 * i + 1] < 200 || p[3 * i + 2] < 200;
  stbi_image_free(p);
  return double(ink) / double(w * h);
}

}  // namespace

TEST_CASE("a tiny experiment runs end to end and writes results, tables and figures", "[experiment]") {
  const fs::path out = fs::temp_directory_path() / "victor_rl_experiment_test";
  fs::remove_all(out);
  const std::string tasks = "\"reach the blue block,open the box\"";
  REQUIRE(run_command("experiment --tasks " + tasks + " --rewards sparse,stage,victor,liv,lorel,victor-task,victor-oracle --seeds 2 "
                      "--steps-scale 0.01 --envs 4 --eval-episodes 4 --per-motion 4 --per-task 3 --reward-steps 5 --out " +
                      out.string()) == 0);

  std::ifstream in(out / "results.json");
  const auto j = nlohmann::json::parse(in);
  REQUIRE(j.size() == 2);
  for (const char* task : {"reach the blue block", "open the box"}) {
    REQUIRE(j.contains(task));
    CHECK(j[task].size() == 7);
    for (const auto& [reward, s] : j[task].items()) {
      REQUIRE(s["per_seed"].size() == 2);
      double mean = 0;
      for (double x : s["per_seed"]) {
        CHECK(x >= 0);
        CHECK(x <= 1);
        mean += x / 2;
      }
      CHECK(double(s["mean"]) == Approx(mean));
      CHECK(double(s["std"]) >= 0);
    }
  }
  std::ifstream tables(out / "tables.md");
  const std::string md((std::istreambuf_iterator<char>(tables)), std::istreambuf_iterator<char>());
  CHECK(md.find("Table 1") != std::string::npos);
  CHECK(md.find("Table 2") != std::string::npos);
  CHECK(md.find("| **VICtoR** |") != std::string::npos);
  CHECK(md.find("| VICtoR, oracle MPE (ceiling) |") != std::string::npos);

  for (const char* png : {"learning_curves.png", "potential_tasks.png", "potential_misordered.png",
                          "potential_correct_incorrect.png"}) {
    INFO(png);
    int w = 0, h = 0;
    const double ink = ink_share(out / png, w, h);
    CHECK(w >= 600);
    CHECK(h >= 400);
    CHECK(ink > 0.02);  // axes, text and curves
    CHECK(ink < 0.6);   // and mostly background
  }
  fs::remove_all(out);
}

TEST_CASE("the experiment command rejects bad command lines", "[experiment]") {
  CHECK(run_command("experiment") == 2);
  CHECK(run_command("experiment --tasks all --rewards sparse --seeds 0 --out /tmp/x") == 2);
  CHECK(run_command("experiment --tasks all --rewards sparse --seeds 1 --out /tmp/x --bogus 1") == 2);
  CHECK(run_command("experiment --tasks \"fly to the moon\" --rewards sparse --seeds 1 --out /tmp/victor_rl_x") == 1);
  CHECK(run_command("experiment --tasks all --rewards telepathy --seeds 1 --out /tmp/victor_rl_x") == 1);
  CHECK(run_command("experiment --tasks all --rewards victor --seeds 1 --mpe-candidates 0 --out /tmp/victor_rl_x") == 2);
}

// MpeSettings::candidates: every candidate is scored on the held-out motion videos and `victor` keeps the best.
TEST_CASE("the zoo keeps the MPE candidate of highest progress concordance", "[experiment]") {
  rl::ZooSettings s;
  s.per_motion = 4;
  s.arbitrary = 4;
  s.mpe.train.steps = 5;
  s.mpe.train.seed = 7;
  s.mpe.progress_bar = false;
  for (int candidates : {1, 3}) {
    INFO(candidates << " candidates");
    s.mpe.candidates = candidates;
    std::ostringstream log;
    const rl::RewardZoo zoo(s, {"victor"}, &log);
    CHECK(zoo.make("victor", 0)->needs_frames());
    const std::string text = log.str();
    const auto line = text.find("progress concordance on held-out motion videos: ");
    REQUIRE(line != std::string::npos);
    std::istringstream in(text.substr(text.find(": ", line) + 2));
    std::vector<double> score;
    std::vector<std::uint64_t> seed;
    double c = 0;
    std::uint64_t sd = 0;
    std::string open, close;
    while (in >> c >> open >> sd >> close) {  // "0.512 (seed 7), ..."
      score.push_back(c);
      seed.push_back(sd);
      CHECK(c >= 0);
      CHECK(c <= 1);
      if (close.back() != ',') break;
    }
    REQUIRE(score.size() == std::size_t(candidates));
    CHECK(seed[0] == 7);  // the first candidate trains from train.seed itself
    CHECK(std::set<std::uint64_t>(seed.begin(), seed.end()).size() == seed.size());
    const auto best = std::size_t(std::max_element(score.begin(), score.end()) - score.begin());
    const auto kept = text.find("keeping candidate ");
    if (candidates == 1) CHECK(kept == std::string::npos);
    else CHECK(text.substr(kept + 18, 1) == std::to_string(best + 1));
  }
}

TEST_CASE("the Table 8 budgets and the reward names are those of the paper", "[experiment]") {
  CHECK(rl::table8_budget(tw::task_index("reach the blue block")) == 30000);
  CHECK(rl::table8_budget(tw::task_index("open the box then open the light then open the drawer then reach the blue block")) == 500000);
  CHECK_THROWS_AS(rl::table8_budget(11), victor::schema_error);
  CHECK(rl::reward_names().size() == 9);
}

TEST_CASE("the stage reward's potential rises stage by stage along an expert video", "[experiment]") {
  const int task = tw::task_index("open the drawer then open the light");
  const auto reward = rl::RewardZoo(rl::ZooSettings{}, {"stage"}, nullptr).make("stage", task);
  const std::vector<double> phi = rl::potential_curve(*reward, tw::run_task(task, 3).frames, task, 32);
  CHECK(phi.front() == 0);
  CHECK(phi.back() == Approx(1));
  CHECK(std::is_sorted(phi.begin(), phi.end()));
  CHECK(std::find(phi.begin(), phi.end(), 0.5f) != phi.end());  // the middle stage is seen
}

// The ceiling reward: the core's OracleVictor on the toy world's geometric motion annotation. Along
// expert videos (which the annotation never saw: the experts label their own frames) its potential
// must climb from low to the goal's 1 with only small dips, e.g. where an approach curves.
TEST_CASE("the oracle VICtoR potential climbs along the expert video of every task", "[experiment]") {
  const rl::RewardZoo zoo(rl::ZooSettings{}, {"victor-oracle"}, nullptr);
  CHECK(zoo.make("victor-oracle", 0)->needs_motion());  // so environments annotate its observations
  CHECK_FALSE(zoo.make("sparse", 0)->needs_motion());
  for (int task = 0; task < tw::task_count; ++task)
    for (std::uint64_t seed : {3, 4}) {
      INFO(tw::task_names[std::size_t(task)] << ", expert seed " << seed);
      const tw::Rollout demo = tw::run_task(task, seed);
      REQUIRE(demo.success);
      const auto reward = zoo.make("victor-oracle", task);
      const std::vector<double> phi = rl::potential_curve(*reward, demo.frames, task, 32);
      double worst_dip = 0, rises = 0;
      for (std::size_t t = 1; t < phi.size(); ++t) {
        worst_dip = std::max(worst_dip, phi[t - 1] - phi[t]);
        rises += phi[t] > phi[t - 1];
      }
      CHECK(phi.front() < 0.6);  // reach tasks start at the nearness of the block, the others near 0
      CHECK(phi.back() == Approx(1));
      CHECK(worst_dip < 0.05);
      CHECK(rises / double(phi.size() - 1) > 0.75);
    }
}
