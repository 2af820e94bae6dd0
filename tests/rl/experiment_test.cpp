// Tests for `victor-toyworld experiment` and its pieces: a tiny configuration runs end to end and
// writes results.json in the documented shape (with where the evaluation episodes end, by the reward and by the
// oracle), the tables and valid, non-trivial PNG figures; the zoo keeps the best of several MPE candidates, or
// averages them, saves the MPE victor reads, reads motion in the halves of the ceiling as victor-oracle and victor
// do, and with held progress never reads less progress than the paper's per-frame reading; bad command lines
// give exit code 2, an unknown task or reward exit code 1, each with a message naming what it refuses.
#include <catch2/catch.hpp>

#include <stb/stb_image.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include "experiment.hpp"
#include "report.hpp"
#include "support/toyworld_cli.hpp"
#include "task_env.hpp"
#include "toy_world/cli/experiment_options.hpp"

namespace fs = std::filesystem;
namespace rl = victor::rl;
namespace tw = victor::toyworld;

namespace {

using victor::test::refused;
using victor::test::run_toyworld;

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

// A zoo that trains its MPEs in moments: 4 videos per motion, 5 steps from seed 7.
rl::ZooSettings tiny_zoo() {
  rl::ZooSettings s;
  s.per_motion = 4;
  s.arbitrary = 4;
  s.mpe.train.steps = 5;
  s.mpe.train.seed = 7;
  s.mpe.progress_bar = false;
  return s;
}

}  // namespace

TEST_CASE("a tiny experiment runs end to end and writes results, tables and figures", "[experiment]") {
  const fs::path out = fs::temp_directory_path() / "victor_rl_experiment_test";
  fs::remove_all(out);
  const std::string tasks = "\"reach the blue block,open the box\"";
  REQUIRE(run_toyworld("experiment --tasks " + tasks +
                       " --rewards sparse,stage,victor,liv,lorel,victor-task,victor-oracle,victor-oracle-motion,"
                       "victor-oracle-progress --seeds 2 "
                       "--steps-scale 0.01 --envs 4 --eval-episodes 4 --per-motion 4 --per-task 3 --reward-steps 5 "
                       "--out " +
                       out.string()) == 0);

  std::ifstream in(out / "results.json");
  const auto j = nlohmann::json::parse(in);
  REQUIRE(j.size() == 2);
  for (const char* task : {"reach the blue block", "open the box"}) {
    REQUIRE(j.contains(task));
    CHECK(j[task].size() == 9);
    for (const auto& [reward, s] : j[task].items()) {
      REQUIRE(s["per_seed"].size() == 2);
      CHECK(s["seeds"] == nlohmann::json::array({0, 1}));
      CHECK(s["end_oracle_potential"]["seeds"] == nlohmann::json::array({0, 1}));
      double mean = 0;
      for (double x : s["per_seed"]) {
        CHECK(x >= 0);
        CHECK(x <= 1);
        mean += x / 2;
      }
      CHECK(double(s["mean"]) == Approx(mean));
      CHECK(double(s["std"]) >= 0);
      // The same evaluation episodes with the policy's most likely actions, per seed.
      REQUIRE(s["greedy_success"]["per_seed"].size() == 2);
      CHECK(s["greedy_success"]["seeds"] == nlohmann::json::array({0, 1}));
      for (double x : s["greedy_success"]["per_seed"]) CHECK((x >= 0 && x <= 1));
      // Where the evaluation episodes end (OracleWatch), by the reward and by the oracle, per seed. The baselines'
      // potentials span [0, 1] along their demonstrations only; the oracle's spans it everywhere.
      INFO(task << ", " << reward);
      REQUIRE(s["end_potential"]["per_seed"].size() == 2);
      REQUIRE(s["end_oracle_potential"]["per_seed"].size() == 2);
      for (double x : s["end_oracle_potential"]["per_seed"]) CHECK((x >= 0 && x <= 1));
      for (int k = 0; k < 2; ++k) {
        const double succeeded = s["per_seed"][k], own = s["end_potential"]["per_seed"][k],
                     oracle = s["end_oracle_potential"]["per_seed"][k];
        CHECK(oracle >= succeeded - 1e-9);  // a successful episode ends at the oracle's 1
        if (reward == "sparse") CHECK(own == Approx(succeeded));  // its potential is the success itself
        if (reward == "victor-oracle") CHECK(own == oracle);      // the same reading twice
      }
      // The escape probe, over both seeds: failed episodes (at most the 4 evaluation episodes of each), where they
      // stopped and, per motion, the rise of both potentials along the experts' way on.
      const auto& escape = s["escape"];
      const int stopped = escape["stopped"], continued = escape["continued"];
      CHECK(stopped == std::lround(8 * (1 - double(s["mean"]))));  // every failure: up to 16 are probed per run
      CHECK(continued <= stopped);
      int stops = 0, walls = 0;
      for (const auto& [motion, m] : escape["motions"].items()) {
        INFO(motion);
        CHECK(tw::find_motion(motion));
        stops += int(m["stops"]);
        walls += int(m["walls"]);  // at most one per continuation, of at least escape_wall
        CHECK(double(m["wall_height"]) >= rl::escape_wall * int(m["walls"]));
        CHECK(int(m["against"]) <= int(m["steps"]));
        if (reward == "victor-oracle") CHECK(double(m["reward_rise"]) == double(m["oracle_rise"]));
      }
      CHECK(stops == stopped);
      CHECK(walls <= continued);
      // Along 16 expert demonstrations from the task's starts (probe_experts), which the experts all finish.
      const auto& experts = s["experts"];
      CHECK(int(experts["stopped"]) == 16);
      CHECK(int(experts["continued"]) == 16);
      int expert_walls = 0;
      for (const auto& [motion, m] : experts["motions"].items()) {
        CHECK(tw::find_motion(motion));
        expert_walls += int(m["walls"]);
        if (reward == "victor-oracle") CHECK(double(m["reward_rise"]) == double(m["oracle_rise"]));
      }
      CHECK(expert_walls <= 16);
      if (reward == "victor-oracle" || reward == "sparse") CHECK(expert_walls == 0);  // neither ever falls there
    }
  }
  std::ifstream tables(out / "tables.md");
  const std::string md((std::istreambuf_iterator<char>(tables)), std::istreambuf_iterator<char>());
  CHECK(md.find("Table 1") != std::string::npos);
  CHECK(md.find("Table 2") != std::string::npos);
  CHECK(md.find("| **VICtoR** |") != std::string::npos);
  CHECK(md.find("| VICtoR, oracle MPE (ceiling) |") != std::string::npos);
  CHECK(md.find("| VICtoR, oracle motion |") != std::string::npos);
  CHECK(md.find("| VICtoR, oracle progress |") != std::string::npos);
  CHECK(md.find("### Where the evaluation episodes end: potential by the reward / by the oracle") != std::string::npos);
  CHECK(md.find("### Along 16 expert demonstrations per task: walls (mean depth)") != std::string::npos);
  CHECK(md.find("| victor-oracle | 0 (0.00) | 0 (0.00) |") != std::string::npos);
  if (int(j["open the box"]["sparse"]["escape"]["stopped"]) > 0)
    CHECK(md.find("### Where `sparse`'s failed episodes stop, and whether it leads on") != std::string::npos);

  // The MPE `victor` read, which eval-reward measures (the zoo's test checks that it is the same model).
  CHECK(tw::checkpoint_format(victor::safetensors::open(out / "victor_mpe.safetensors")) == "victor-mpe");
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

  // A run depends on its own PPO seed alone: seed 1 on its own (--first-seed 1) ends its episodes where it did as
  // the second of two. --escape-episodes bounds the probe, and tables.md says the bound it used.
  const fs::path more = fs::temp_directory_path() / "victor_rl_experiment_test_more";
  fs::remove_all(more);
  REQUIRE(run_toyworld("experiment --tasks " + tasks +
                       " --rewards victor-oracle --seeds 1 --first-seed 1 --escape-episodes 1 --expert-demonstrations 0"
                       " --steps-scale 0.01 "
                       "--envs 4 --eval-episodes 4 --per-motion 4 --per-task 3 --reward-steps 5 --out " +
                       more.string()) == 0);
  std::ifstream more_in(more / "results.json");
  const auto k = nlohmann::json::parse(more_in);
  for (const char* task : {"reach the blue block", "open the box"}) {
    INFO(task);
    const auto& one = k[task]["victor-oracle"];
    REQUIRE(one["per_seed"].size() == 1);
    CHECK(one["seeds"] == nlohmann::json::array({1}));  // results.json names the seed, so rows can be pooled
    CHECK(double(one["end_oracle_potential"]["per_seed"][0]) ==
          double(j[task]["victor-oracle"]["end_oracle_potential"]["per_seed"][1]));
    CHECK(int(one["escape"]["stopped"]) <= 1);
    CHECK_FALSE(one.contains("experts"));  // --expert-demonstrations 0: not probed
  }
  std::ifstream more_tables(more / "tables.md");
  const std::string more_md((std::istreambuf_iterator<char>(more_tables)), std::istreambuf_iterator<char>());
  if (int(k["open the box"]["victor-oracle"]["escape"]["stopped"]) > 0)
    CHECK(more_md.find("From the last world of up to 1 failed evaluation episodes per run") != std::string::npos);
  CHECK(more_md.find("expert demonstrations per task") == std::string::npos);
  CHECK_FALSE(fs::exists(more / "victor_mpe.safetensors"));  // victor-oracle trains no MPE
  fs::remove_all(more);
  fs::remove_all(out);
}

// Each refusal says what it refuses on its first line, and a refused run writes nothing.
TEST_CASE("the experiment command rejects bad command lines", "[experiment]") {
  const fs::path out = fs::temp_directory_path() / ("victor_rl_refused_" + std::to_string(::getpid()));
  const std::string run = "experiment --tasks all --rewards stage --seeds 1 --out " + out.string() + " ";
  refused("experiment", 2, "missing option --tasks");
  refused("experiment --tasks all --rewards sparse --seeds 1", 2, "missing option --out");
  refused("experiment --tasks , --rewards stage --seeds 1 --out " + out.string(), 2, "need at least one name");
  refused(run + "--seeds 0", 2, "given twice");
  refused("experiment --tasks all --rewards sparse --seeds 0 --out " + out.string(), 2,
          "--seeds expects a number in [1, 100], got \"0\"");
  refused(run + "--bogus 1", 2, "unknown argument \"--bogus\"");
  refused("experiment --tasks \"fly to the moon\" --rewards sparse --seeds 1 --out " + out.string(), 1,
          "unknown task \"fly to the moon\"");
  refused("experiment --tasks all --rewards sparse,telepathy --seeds 1 --out " + out.string(), 1,
          "unknown reward \"telepathy\"; known rewards: sparse, stage");
  refused(run + "--mpe-ensemble 1", 2, "unknown argument \"1\"");  // a switch takes no value
  // Out of range: the option, its range and the value given.
  for (const auto& [bad, fault] : std::vector<std::pair<std::string, std::string>>{
           {"--first-seed -1", "--first-seed expects a number in [0, 1000000], got \"-1\""},
           {"--escape-episodes -1", "--escape-episodes expects"},
           {"--expert-demonstrations -1", "--expert-demonstrations expects"},
           {"--mpe-candidates 0", "--mpe-candidates expects a number in [1, 64], got \"0\""},
           {"--mpe-candidates 3 --mpe-score best", "--mpe-score expects concordance or falls, got \"best\""},
           {"--mpe-score falls", "--mpe-score chooses among --mpe-candidates K (K >= 2)"},
           {"--mpe-candidates 3 --mpe-ensemble --mpe-score falls", "is not for --mpe-ensemble"},
           {"--shaping-gamma 0.3", "--shaping-gamma expects a number in [0.5, 1], got \"0.3\""},
           {"--progress-contrast -1", "--progress-contrast expects"},
           {"--neighbour-negatives 1.5", "--neighbour-negatives expects a number in [0, 1], got \"1.5\""},
           {"--held-out-range", "--held-out-range needs --advance-progress P or --calibrated-progress E"},
           {"--in-order-motions --held-out-range", "--held-out-range needs"},
           {"--per-task 2", "--per-task expects a number in [3, 10000], got \"2\""},
           {"--calibrated-progress 1.5", "--calibrated-progress expects a number in [0, 1], got \"1.5\""},
           {"--handover-starts 2", "--handover-starts expects"},
           {"--decoys -1", "--decoys expects"},
           {"--envs 0", "--envs expects a number in [1, 1024], got \"0\""},
           {"--envs -1", "--envs expects"},
           {"--ppo-lr 0", "--ppo-lr expects a number in [1e-07, 1], got \"0\""},
           {"--ppo-entropy -0.1", "--ppo-entropy expects"},
           {"--ppo-entropy-final -0.1", "--ppo-entropy-final expects"},
           {"--ppo-epochs 0", "--ppo-epochs expects"},
           {"--ppo-rollout 0", "--ppo-rollout expects"},
           {"--ppo-minibatch 0", "--ppo-minibatch expects"},
           {"--frame-size 16", "--frame-size expects a number in [32, 256], got \"16\""},
           {"--frame-size 300", "--frame-size expects"},
           {"--frame-size 0", "--frame-size expects"},
           {"--views 3", "--views expects a number in [1, 2], got \"3\""},
           {"--views 0", "--views expects"},
           {"--context-lag -1", "--context-lag expects"},
           {"--anchor -1", "--anchor expects a number in [0, 1000], got \"-1\""},
           // --calibrated-motions: only with --calibrated-progress, with a motion, and each a motion of the schema.
           {"--calibrated-motions \"reach the blue block\"", "--calibrated-motions needs --calibrated-progress"},
           {"--calibrated-progress 1 --calibrated-motions \" , \"", "--calibrated-motions needs a motion"},
           // --advance-progress: only with --in-order-motions, and in (0, 1].
           {"--advance-progress 0.8", "--advance-progress P needs --in-order-motions"},
           {"--in-order-motions --advance-progress 0", "--advance-progress expects P in (0, 1], got 0"},
           {"--in-order-motions --advance-progress 1.2", "--advance-progress expects a number in [0, 1], got \"1.2\""},
           {"--in-order-motions --advance-progress -0.5", "--advance-progress expects"},
           // --lapse-progress: only with --advance-progress P, and in (0, P).
           {"--in-order-motions --lapse-progress 0.4", "--lapse-progress L needs --advance-progress P"},
           {"--in-order-motions --advance-progress 0.8 --lapse-progress 0", "--lapse-progress expects L in (0, 0.8)"},
           {"--in-order-motions --advance-progress 0.8 --lapse-progress 0.8", "--lapse-progress expects L in (0, 0.8)"},
           {"--in-order-motions --advance-progress 0.8 --lapse-progress 0.9", "got \"0.9\""},
           {"--in-order-motions --advance-progress 0.8 --lapse-progress -0.1", "got \"-0.1\""},
           // --motion-context-only: only with a motion context, which `victor` lacks by default.
           {"--motion-context-only", "--motion-context-only needs a motion context"},
           {"--context-lag 0 --motion-context-only", "--motion-context-only needs a motion context"},
           // --anchor-to-go and --anchor-elapsed: one target, and only with the progress anchor weighted.
           {"--anchor 0 --anchor-to-go",
            "--anchor-to-go sets the progress anchor's target; it needs --anchor W with W > 0"},
           {"--anchor 0 --anchor-elapsed", "--anchor-elapsed sets the progress anchor's target; it needs --anchor W"},
           {"--anchor-to-go --anchor-elapsed", "--anchor-to-go and --anchor-elapsed are two targets"},
           // --progress-ema and --held-progress: one memory, the average's weight in [0, 0.99].
           {"--progress-ema 1", "--progress-ema expects a number in [0, 0.99], got \"1\""},
           {"--progress-ema -0.1", "--progress-ema expects"},
           {"--progress-ema 0.5 --held-progress", "--progress-ema and --held-progress are two memories"}}) {
    refused(run + bad, 2, fault);
  }
  refused(run + "--calibrated-progress 1 --calibrated-motions \"reach the blue block,fly\"", 1,
          "--calibrated-motions: unknown motion \"fly\"; allowed: ");
  CHECK_FALSE(fs::exists(out));
}

// experiment and demo parse the shared options from one list (shared_options), which the usage documents whole.
TEST_CASE("experiment and demo accept and check every shared option", "[experiment]") {
  for (auto name : rl::shared_option_names) {
    INFO(name);
    CHECK(rl::shared_options_usage.find(std::string("[") + std::string(name) + " ") != std::string_view::npos);
    for (std::string command : {"experiment --tasks all --rewards stage --seeds 1 --out /tmp/victor_rl_x", "demo"})
      refused(command + " " + std::string(name) + " not-a-number", 2, std::string(name));
  }
  for (auto name : rl::shared_switch_names) {  // a switch takes no value: a stray one is refused
    INFO(name);
    CHECK(rl::shared_options_usage.find(name) != std::string_view::npos);
    refused("demo " + std::string(name) + " 1", 2, "unknown argument \"1\"");
  }
  refused("demo --ppo-obs-norm 2", 2, "--ppo-obs-norm expects a number in [0, 1]");
  refused("demo --tasks all", 2, "unknown argument \"--tasks\"");     // experiment's own options
  refused("demo --per-task 5", 2, "unknown argument \"--per-task\"");  // demo trains no reward on task videos
  const rl::ExperimentOptions o = rl::experiment_options(
      rl::shared_options({"--out", "x", "--shaping-gamma", "0.9", "--mpe-ensemble", "--seed", "5",
                          "--progress-contrast", "0.25", "--calibrated-progress", "0.8", "--handover-starts", "0.5",
                          "--decoys", "12", "--skip-start-frame", "--in-order-motions", "--envs", "3",
                          "--ppo-lr", "1e-4", "--ppo-entropy", "0.05", "--ppo-entropy-final", "0.005",
                          "--ppo-epochs", "4", "--ppo-rollout", "64", "--ppo-minibatch", "32",
                          "--ppo-gae-lambda", "0.98", "--ppo-obs-norm", "1",
                          "--escape-episodes", "3", "--expert-demonstrations", "5", "--advance-progress", "0.75",
                          "--lapse-progress", "0.4",
                          "--frame-size", "96", "--views", "2", "--context-lag", "2", "--motion-context-only",
                          "--anchor", "2", "--anchor-elapsed", "--progress-ema", "0.75", "--lambda-m", "12.5",
                          "--success-bonus", "36", "--neighbour-negatives", "0.5", "--held-out-range"},
                         {"--out"}));
  CHECK(o.experiment.envs == 3);
  CHECK(o.experiment.ppo.lr == 1e-4);
  CHECK(o.experiment.ppo.entropy == 0.05);
  CHECK(o.experiment.ppo.entropy_final == 0.005);
  CHECK(o.experiment.ppo.epochs == 4);
  CHECK(o.experiment.ppo.steps_per_env == 64);
  CHECK(o.experiment.ppo.minibatch == 32);
  CHECK(o.experiment.ppo.gae_lambda == 0.98);
  CHECK(o.experiment.ppo.normalise_observations);
  CHECK(o.experiment.escape_episodes == 3);
  CHECK(o.experiment.expert_demonstrations == 5);
  CHECK(o.zoo.shaping_gamma == Approx(0.9f));
  CHECK(o.zoo.mpe.train.weights.progress_contrast == 0.25);
  CHECK(o.zoo.mpe.train.neighbour_negatives == 0.5);
  CHECK(o.zoo.mpe.calibrated_progress == 0.8f);
  CHECK(o.zoo.mpe.lambda_m == 12.5f);
  CHECK(o.experiment.success_bonus == 36);
  CHECK(o.zoo.mpe.calibrated_motions.empty());  // every motion
  CHECK(o.zoo.handover_starts == 0.5);
  CHECK(o.zoo.decoys == 12);
  CHECK(o.zoo.skip_start_frame);
  CHECK(o.zoo.mpe.selection.in_order);
  CHECK(o.zoo.mpe.advance_progress == 0.75f);
  CHECK(o.zoo.mpe.lapse_progress == 0.4f);
  CHECK(o.zoo.mpe.held_out_range);
  CHECK(o.zoo.frame == 96);  // the videos' and the environments' frames alike
  CHECK(o.zoo.views == 2);
  CHECK(o.zoo.mpe.heads.context_lag == 2);
  CHECK(!o.zoo.mpe.heads.progress_context);  // the motion head alone reads the context
  CHECK(o.zoo.mpe.train.weights.anchor == 2);
  CHECK(!o.zoo.mpe.train.anchor_to_go);  // the elapsed target
  CHECK(o.zoo.mpe.progress_memory.ema == 0.75f);
  CHECK(rl::experiment_options(rl::shared_options({"--held-progress"}, {})).zoo.mpe.progress_memory.held);
  CHECK(rl::experiment_options(rl::shared_options({"--anchor", "0"}, {})).zoo.mpe.train.weights.anchor == 0);
  const rl::ExperimentOptions some = rl::experiment_options(rl::shared_options(
      {"--calibrated-progress", "1", "--calibrated-motions", "lift the grasped blue block, reach the blue block"}, {}));
  const auto schema = victor::schemas::paper_sim();
  CHECK(some.zoo.mpe.calibrated_motions == std::vector<victor::MotionId>{schema->motion_index("lift the grasped blue block"),
                                                                         schema->motion_index("reach the blue block")});
  const rl::ExperimentOptions paper = rl::experiment_options(rl::shared_options({}, {}));
  CHECK(paper.zoo.mpe.train.weights.progress_contrast == 0);  // the paper's L_total
  CHECK(paper.zoo.mpe.train.neighbour_negatives == 0);        // and its draw of l^{≠b}
  CHECK(paper.zoo.mpe.train.weights.anchor == 4);             // but for the progress anchor
  CHECK(paper.zoo.mpe.train.anchor_to_go);                    // to go (victor_training)
  CHECK(paper.zoo.mpe.calibrated_progress == 0);              // and WellPosedProgress{lambda_m}
  CHECK(paper.zoo.mpe.lambda_m == 0);                         // at the lambda_m of the measured range
  CHECK(!paper.zoo.mpe.held_out_range);                       // measured on the training videos
  CHECK(paper.experiment.success_bonus == 1);                 // the sparse success reward of 1
  CHECK(paper.experiment.ppo.gae_lambda == 0.95);             // PPO's GAE as SB3's
  CHECK(!paper.experiment.ppo.normalise_observations);        // on raw observations
  CHECK(paper.zoo.handover_starts == 0);                      // and motion videos from random starts
  CHECK(!paper.zoo.skip_start_frame);                         // that keep their start frame
  CHECK(paper.zoo.decoys == 0);                               // and the arbitrary videos alone as l^n
  CHECK(paper.zoo.views == 1);                                // one camera
  CHECK(!paper.zoo.mpe.selection.in_order);                   // and motion* per frame, at any candidate
  CHECK(paper.zoo.mpe.advance_progress == 0);
  CHECK(paper.zoo.mpe.lapse_progress == 0);
  CHECK(paper.zoo.frame == 64);
  CHECK(paper.zoo.mpe.heads.context_lag == 0);  // the paper's single-frame heads
  CHECK(!paper.zoo.mpe.progress_memory.active());  // and each frame's progress on its own
  CHECK(paper.experiment.ppo.lr == 3e-3);                       // Table 12's learning rate
  CHECK(paper.experiment.ppo.epochs == rl::PpoConfig{}.epochs);  // and PpoConfig's own defaults
  CHECK(paper.experiment.ppo.entropy == 0.03);                  // but for a larger entropy bonus
  CHECK(!paper.experiment.ppo.entropy_final);                   // held for the whole run
  CHECK(paper.experiment.envs == rl::ExperimentSettings{}.envs);
  CHECK(o.zoo.mpe.ensemble);
  CHECK(o.zoo.seed == 5);
  CHECK(o.zoo.mpe.train.seed == 5);
}

// MpeSettings::candidates: every candidate is scored on the held-out motion videos and `victor` keeps the best
// by MpeSettings::candidate_score: the highest concordance, or the lowest progress falls.
TEST_CASE("the zoo keeps the MPE candidate of highest progress concordance or lowest falls", "[experiment]") {
  rl::ZooSettings s = tiny_zoo();
  std::vector<double> logged_concordance, logged_falls;  // of the 3 candidates, as first scored
  for (const auto& [candidates, by] : std::vector<std::pair<int, rl::CandidateScore>>{
           {1, rl::CandidateScore::concordance},
           {3, rl::CandidateScore::concordance},
           {3, rl::CandidateScore::falls}}) {
    const bool by_falls = by == rl::CandidateScore::falls;
    INFO(candidates << " candidates, by " << (by_falls ? "falls" : "concordance"));
    s.mpe.candidates = candidates;
    s.mpe.candidate_score = by;
    std::ostringstream log;
    const rl::RewardZoo zoo(s, {"victor"}, &log);
    CHECK(zoo.make("victor", 0)->needs_frames());
    const std::string text = log.str();
    const auto line = text.find("progress concordance on held-out motion videos: ");
    REQUIRE(line != std::string::npos);
    std::istringstream in(text.substr(text.find(": ", line) + 2));
    std::vector<double> concordance, falls;
    std::vector<std::uint64_t> seed;
    double c = 0, f = 0, lambda_m = 0;
    std::uint64_t sd = 0;
    std::string comma, falls_name, open, comma2, name, close;
    // "0.512, falls 0.123 (seed 7, lambda_m 10.61); ..."
    while (in >> c >> comma >> falls_name >> f >> open >> sd >> comma2 >> name >> lambda_m >> close) {
      concordance.push_back(c);
      falls.push_back(f);
      seed.push_back(sd);
      CHECK(c >= 0);
      CHECK(c <= 1);
      CHECK(falls_name == "falls");
      CHECK(f >= 0);
      CHECK(f <= 1);
      CHECK(name == "lambda_m");
      CHECK(lambda_m > 0);  // chosen from each candidate's progress range
      if (close.back() != ';') break;
    }
    REQUIRE(concordance.size() == std::size_t(candidates));
    CHECK(seed[0] == 7);  // the first candidate trains from train.seed itself
    CHECK(std::set<std::uint64_t>(seed.begin(), seed.end()).size() == seed.size());
    const auto best = std::size_t(by_falls ? std::min_element(falls.begin(), falls.end()) - falls.begin()
                                           : std::max_element(concordance.begin(), concordance.end()) -
                                                 concordance.begin());
    const auto kept = text.find("keeping candidate ");
    if (candidates == 1) {
      CHECK(kept == std::string::npos);
      continue;
    }
    REQUIRE(kept != std::string::npos);
    CHECK(text.substr(kept + 18, text.find('\n', kept) - kept - 18) ==
          std::to_string(best + 1) + " by its " + (by_falls ? "falls" : "concordance"));
    if (logged_falls.empty()) logged_concordance = concordance, logged_falls = falls;
    CHECK(concordance == logged_concordance);  // the score chooses; it does not change what is trained
    CHECK(falls == logged_falls);
  }
}

// MpeSettings::ensemble: `victor` averages the potentials of every candidate, each the reward that a zoo of that
// candidate alone gives (the same videos: they follow ZooSettings::seed, not the MPE's training seed).
TEST_CASE("the zoo's ensemble averages the potentials of its MPE candidates", "[experiment]") {
  rl::ZooSettings s = tiny_zoo();
  s.mpe.candidates = 2;
  s.mpe.ensemble = true;
  std::ostringstream log;
  const rl::RewardZoo ensemble(s, {"victor"}, &log);
  CHECK(log.str().find("averaging the potentials of all 2 candidates") != std::string::npos);
  const int task = tw::task_index("pick the blue block");
  const std::vector<tw::World> frames = tw::run_task(task, 3).frames;
  const std::vector<double> mean = rl::potential_curve(*ensemble.make("victor", task), frames, task, {s.frame});
  std::vector<std::vector<double>> alone;
  for (int k : {0, 1}) {
    rl::ZooSettings one = s;
    one.mpe.candidates = 1;
    one.mpe.train.seed = rl::candidate_seed(s.mpe, k);
    const auto reward = rl::RewardZoo(one, {"victor"}, nullptr).make("victor", task);
    alone.push_back(rl::potential_curve(*reward, frames, task, {s.frame}));
  }
  REQUIRE(mean.size() == frames.size());
  REQUIRE(alone[0].size() == mean.size());
  double apart = 0;
  for (std::size_t t = 0; t < mean.size(); ++t) {
    CHECK(mean[t] == Approx((alone[0][t] + alone[1][t]) / 2).margin(1e-6));
    apart = std::max(apart, std::abs(alone[0][t] - alone[1][t]));
  }
  CHECK(apart > 1e-3);  // two different models, so their mean is neither one
}

// RewardZoo::save_victor_mpes (experiment's victor_mpe.safetensors): the file holds the MPE `victor` read, so the
// reward rebuilt from it gives victor's potential on every frame, and its provenance says where it came from; with
// an ensemble, one file per candidate; without `victor`, none.
TEST_CASE("the zoo saves the MPE victor reads as a checkpoint that gives the same potentials", "[experiment]") {
  const fs::path dir = fs::temp_directory_path() / ("victor_rl_saved_mpe_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  rl::ZooSettings s = tiny_zoo();
  const rl::RewardZoo zoo(s, {"victor"}, nullptr);
  const auto written = zoo.save_victor_mpes(dir, {{"command", "victor-toyworld experiment"}});
  REQUIRE(written == std::vector<fs::path>{dir / "victor_mpe.safetensors"});
  const auto schema = victor::schemas::paper_sim();
  const tw::MpeCheckpoint saved = tw::MpeCheckpoint::load(written.front(), *schema);
  const auto provenance = tw::read_provenance(victor::safetensors::open(written.front()), written.front());
  CHECK(provenance["command"] == "victor-toyworld experiment");
  CHECK(provenance["mpe_seed"] == 7);
  CHECK(provenance["progress_range_videos"] == "training");
  CHECK(double(provenance["concordance"]) >= 0);
  CHECK(double(provenance["concordance"]) <= 1);
  CHECK(double(provenance["progress_falls"]) >= 0);
  CHECK(double(provenance["progress_falls"]) <= 1);
  REQUIRE(saved.progress_range);
  const rl::TrainedMpe rebuilt{saved.mpe, *saved.progress_range, saved.lambda_m};
  const int task = tw::task_index("open the box then pick the blue block");
  const std::vector<tw::World> frames = tw::run_task(task, 3).frames;
  const auto phi = rl::potential_curve(*zoo.make("victor", task), frames, task, {s.frame});
  const auto again = rl::potential_curve(*rl::victor_reward<victor::Hierarchical>(rebuilt, zoo.settings().mpe, task, 1),
                                         frames, task, {s.frame});
  REQUIRE(phi.size() == frames.size());
  CHECK(again == phi);
  CHECK(*std::max_element(phi.begin(), phi.end()) > *std::min_element(phi.begin(), phi.end()));

  s.mpe.candidates = 2;
  s.mpe.ensemble = true;
  const auto both = rl::RewardZoo(s, {"victor"}, nullptr).save_victor_mpes(dir, nlohmann::json::object());
  CHECK(both == std::vector<fs::path>{dir / "victor_mpe_1.safetensors", dir / "victor_mpe_2.safetensors"});
  const auto seed_of = [](const fs::path& p) {
    return tw::read_provenance(victor::safetensors::open(p), p)["mpe_seed"];
  };
  CHECK(seed_of(both[0]) == 7);
  CHECK(seed_of(both[1]) == rl::candidate_seed(s.mpe, 1));
  CHECK(rl::RewardZoo(s, {"victor-oracle", "stage"}, nullptr).save_victor_mpes(dir, {}).empty());
  fs::remove_all(dir);
}

// The halves inside the zoo's pipeline: its tiny MPE, along an expert video of a one-stage task of several motions.
TEST_CASE("the zoo's halves of the ceiling read motion as victor-oracle and as victor do", "[experiment]") {
  const rl::ZooSettings s = tiny_zoo();
  const std::vector<std::string> names = {"victor", "victor-oracle", "victor-oracle-motion", "victor-oracle-progress"};
  const rl::RewardZoo zoo(s, names, nullptr);
  const int task = tw::task_index("move the blue block to the drawer");
  const std::vector<std::vector<tw::World>> video = {tw::run_task(task, 3).frames};
  std::vector<std::vector<float>> phi;
  std::vector<std::vector<std::optional<victor::MotionId>>> reads;
  for (const auto& name : names) {
    const auto reward = zoo.make(name, task);
    CHECK(reward->needs_frames() == (name != "victor-oracle"));
    CHECK(reward->needs_motion() == (name != "victor"));
    std::vector<std::vector<std::optional<victor::MotionId>>> r;
    phi.push_back(rl::replay_potentials(*reward, video, task, {s.frame}, &r).front());
    reads.push_back(r.front());
  }
  CHECK(reads[2] == reads[1]);  // oracle motion: the annotation's motion on every frame
  CHECK(reads[3] == reads[0]);  // oracle progress: victor's motion*
  CHECK(reads[0] != reads[1]);  // a tiny MPE misreads some motions, so the two differ
  CHECK(phi[2] != phi[1]);      // and neither half is the ceiling, nor victor
  CHECK(phi[3] != phi[1]);
  CHECK(phi[2] != phi[0]);
  CHECK(phi[3] != phi[0]);
}

// MpeSettings::progress_memory (--held-progress): the same MPE, the same motion*, and progress once read is kept
// within it, so the potential is nowhere below the paper's per-frame reading and above it where progress fell.
TEST_CASE("the zoo's victor with held progress reads the paper's motion* and never less progress", "[experiment]") {
  rl::ZooSettings s = tiny_zoo();
  const rl::RewardZoo paper(s, {"victor"}, nullptr);
  s.mpe.progress_memory.held = true;
  const rl::RewardZoo held(s, {"victor"}, nullptr);
  const int task = tw::task_index("move the blue block to the drawer");
  const std::vector<std::vector<tw::World>> video = {tw::run_task(task, 3).frames};
  std::vector<std::vector<std::optional<victor::MotionId>>> paper_reads, held_reads;
  const auto phi = rl::replay_potentials(*paper.make("victor", task), video, task, {s.frame}, &paper_reads).front();
  const auto kept = rl::replay_potentials(*held.make("victor", task), video, task, {s.frame}, &held_reads).front();
  CHECK(held_reads == paper_reads);
  REQUIRE(kept.size() == phi.size());
  int above = 0;
  for (std::size_t t = 0; t < phi.size(); ++t) {
    CHECK(kept[t] >= phi[t] - 1e-6f);
    above += kept[t] > phi[t] + 1e-6f;
  }
  CHECK(above > 0);  // a tiny MPE's progress falls within a motion*, and the memory keeps it
}

// ZooSettings::frame (--frame-size): the videos are rendered, and the MPE reads them, at that size rather than 64.
TEST_CASE("the zoo trains and reads the MPE at its frame size", "[experiment]") {
  const int task = tw::task_index("pick the blue block");
  const std::vector<tw::World> frames = tw::run_task(task, 3).frames;
  std::vector<std::vector<double>> curve;
  for (int size : {64, 48}) {
    INFO(size);
    rl::ZooSettings s = tiny_zoo();
    s.frame = size;
    const rl::VideoSet videos = rl::motion_videos(*victor::schemas::paper_sim(), 3, {s.frame}, 1);
    CHECK(videos.videos.front().frames.front().width == size);
    const rl::RewardZoo zoo(s, {"victor"}, nullptr);
    CHECK(zoo.settings().mpe.encoder.input == size);  // set by the zoo from the frame size
    CHECK(zoo.settings().mpe.encoder.input_height == 0);
    const auto reward = zoo.make("victor", task);
    curve.push_back(rl::potential_curve(*reward, frames, task, {size}));
    REQUIRE(curve.back().size() == frames.size());
    for (double phi : curve.back()) CHECK(std::isfinite(phi));
  }
  CHECK(curve[0] != curve[1]);  // the same videos and seeds, seen at another size
}

// ZooSettings::views (--views 2): every frame, of the videos and of the environments, stacks the two cameras'
// views, and the MPE reads the whole stacked frame (its input height twice its width).
TEST_CASE("the zoo renders and reads frames of two camera views", "[experiment]") {
  const int task = tw::task_index("open the drawer");
  const std::vector<tw::World> frames = tw::run_task(task, 3).frames;
  rl::ZooSettings s = tiny_zoo();
  const std::vector<double> one = rl::potential_curve(*rl::RewardZoo(s, {"victor"}, nullptr).make("victor", task),
                                                      frames, task, {s.frame});
  s.views = 2;
  const rl::RewardZoo zoo(s, {"victor"}, nullptr);
  CHECK(zoo.frame().size == s.frame);
  CHECK(zoo.frame().views == 2);
  CHECK(zoo.settings().mpe.encoder.input == s.frame);  // the MPE reads the stacked frame whole
  CHECK(zoo.settings().mpe.encoder.input_height == 2 * s.frame);
  const rl::VideoSet videos = rl::motion_videos(*victor::schemas::paper_sim(), 3, zoo.frame(), 1);
  const victor::ImageView f = videos.videos[0].frames[0];  // a view into `videos`, which must outlive it
  CHECK(f.width == s.frame);
  CHECK(f.height == 2 * s.frame);
  const auto reward = zoo.make("victor", task);
  rl::WorldObserver observer(zoo.frame());  // an environment's
  victor::Observation o;
  observer.observe(frames.front(), task, false, *reward, o);
  CHECK(o.frame.width == s.frame);
  CHECK(o.frame.height == 2 * s.frame);
  const std::vector<double> two = rl::potential_curve(*reward, frames, task, zoo.frame());
  REQUIRE(two.size() == frames.size());
  for (double phi : two) CHECK(std::isfinite(phi));
  CHECK(two != one);
}

// ZooSettings::handover_starts: motion_videos' `handover` share of videos begins at toyworld::handover_start.
TEST_CASE("a handover share of motion videos starts where another object's stage has ended", "[experiment]") {
  const auto schema = victor::schemas::paper_sim();
  const rl::VideoSet paper = rl::motion_videos(*schema, 4, {16}, 9);
  const rl::VideoSet none = rl::motion_videos(*schema, 4, {16}, 9, 0.0);
  const rl::VideoSet all = rl::motion_videos(*schema, 4, {16}, 9, 1.0);
  const rl::VideoSet half = rl::motion_videos(*schema, 4, {16}, 9, 0.5);
  REQUIRE(all.videos.size() == 4 * 15);
  REQUIRE(paper.videos.size() == all.videos.size());
  REQUIRE(half.videos.size() == all.videos.size());
  auto same_start = [](const victor::TrainingVideo& a, const victor::TrainingVideo& b) {
    const victor::ImageView x = a.frames.front(), y = b.frames.front();
    return a.motion == b.motion && std::equal(x.data, x.data + x.row_stride() * x.height, y.data);
  };
  int unchanged = 0, moved = 0, from_paper = 0;
  for (std::size_t i = 0; i < all.videos.size(); ++i) {
    unchanged += same_start(paper.videos[i], none.videos[i]);
    moved += !same_start(paper.videos[i], all.videos[i]);
    from_paper += same_start(paper.videos[i], half.videos[i]);
  }
  CHECK(unchanged == 60);  // share 0 is the paper's videos
  CHECK(moved >= 55);      // share 1 starts (nearly) every video elsewhere: a few motions start at their holder
  CHECK(from_paper >= 15);  // share 0.5, about half of each
  CHECK(from_paper <= 45);
}

// ZooSettings::skip_start_frame: motion_videos' `skip_start` drops each video's start frame (progress 0; for a
// chained motion, its predecessor's last frame), so that a video begins at its first command's frame.
TEST_CASE("motion videos without their start frame begin one step in", "[experiment]") {
  const auto schema = victor::schemas::paper_sim();
  const rl::VideoSet paper = rl::motion_videos(*schema, 4, {16}, 9);
  const rl::VideoSet skipped = rl::motion_videos(*schema, 4, {16}, 9, 0.0, true);
  REQUIRE(skipped.videos.size() == paper.videos.size());
  int one_step_in = 0;
  for (std::size_t i = 0; i < paper.videos.size(); ++i) {
    INFO(i);
    const auto &p = paper.videos[i], &s = skipped.videos[i];
    CHECK(s.motion == p.motion);
    CHECK(s.frames.size() >= 3);
    REQUIRE(skipped.progress[i].size() == s.frames.size());
    REQUIRE(s.states.size() == s.frames.size());
    CHECK(paper.progress[i].front() == 0);
    CHECK(skipped.progress[i].front() > 0);  // no start frame left
    CHECK(skipped.progress[i].back() == 1);
    const victor::ImageView a = p.frames[1], b = s.frames.front();
    const bool same = std::equal(a.data, a.data + a.row_stride() * a.height, b.data);
    one_step_in += s.frames.size() + 1 == p.frames.size() && same;
  }
  CHECK(one_step_in >= 55);  // the same expert videos but where a 3-frame one gave way to the next
  rl::VideoSet set;
  const tw::Renderer renderer(16, 16);
  const tw::SchemaMap map(*schema);
  tw::Rollout r = tw::run_motion(tw::random_start(tw::Motion::reach_block, 1), tw::Motion::reach_block, 2);
  REQUIRE(r.frames.size() >= 3);
  CHECK_THROWS_WITH(set.add(r, 0, renderer, map, victor::arbitrary_motion, r.frames.size()),
                    Catch::Contains("cannot begin at frame " + std::to_string(r.frames.size())));
  r.progress.pop_back();
  CHECK_THROWS_WITH(set.add(r, 0, renderer, map), Catch::Contains("progress values, expected one per frame"));
  CHECK(set.videos.empty());  // nothing half-added
  CHECK(set.frames.empty());
}

// ZooSettings::decoys: add_decoy_videos appends decoys of the 9 motions that move an object, as arbitrary movement.
TEST_CASE("decoy videos join the arbitrary videos, of every motion that moves an object", "[experiment]") {
  const auto schema = victor::schemas::paper_sim();
  rl::VideoSet set = rl::arbitrary_videos(*schema, 3, 5, {16}, 2);
  rl::add_decoy_videos(set, *schema, 2, {16}, 4);
  REQUIRE(set.videos.size() == 3 + 9 * 2);
  const tw::SchemaMap map(*schema);
  std::set<victor::MotionId> mimicked;
  for (std::size_t i = 0; i < set.videos.size(); ++i) {
    const auto& v = set.videos[i];
    CHECK(v.motion == victor::arbitrary_motion);
    CHECK(v.frames.size() >= 3);
    for (const auto& st : v.states) CHECK(st == v.states.front());  // no object moves
    if (i < 3) CHECK(v.mimics == victor::arbitrary_motion);         // the paper's arbitrary videos mimic nothing
    else mimicked.insert(v.mimics);
  }
  std::set<victor::MotionId> expected;
  for (int m = 0; m < tw::motion_count; ++m)
    if (tw::has_decoy(tw::Motion(m))) expected.insert(map.motion(tw::Motion(m)));
  CHECK(mimicked == expected);  // each decoy names the motion whose path it retraces
  // Decoys of one motion differ (fresh videos and block spots), and the set is seeded.
  auto same = [](const victor::TrainingVideo& a, const victor::TrainingVideo& b) {
    const victor::ImageView x = a.frames.back(), y = b.frames.back();
    return std::equal(x.data, x.data + x.row_stride() * x.height, y.data);
  };
  CHECK_FALSE(same(set.videos[3], set.videos[4]));
  rl::VideoSet again;
  rl::add_decoy_videos(again, *schema, 2, {16}, 4);
  REQUIRE(again.videos.size() == 9 * 2);
  for (std::size_t i = 0; i < again.videos.size(); ++i) CHECK(same(again.videos[i], set.videos[3 + i]));
}

// MpeSettings::lambda_m: 0 reads the paper's rule off the measured range (choose_lambda_m); above 0, that value.
TEST_CASE("train_mpe chooses lambda_m from the progress range unless it is given one", "[experiment]") {
  rl::ZooSettings s = tiny_zoo();
  const auto schema = victor::schemas::paper_sim();
  const rl::VideoSet motions = rl::motion_videos(*schema, s.per_motion, {s.frame}, 1);
  const rl::VideoSet arbitrary = rl::arbitrary_videos(*schema, s.arbitrary, s.arbitrary_length, {s.frame}, 2);
  const victor::Matrix text = victor::motion_text_table(*schema, s.mpe.text);
  const rl::TrainedMpe chosen = rl::train_mpe(s.mpe, text, motions, arbitrary);
  CHECK(chosen.lambda_m == victor::choose_lambda_m(chosen.range));
  s.mpe.lambda_m = 2 * chosen.lambda_m;  // the same model and range, read on twice the scale
  const rl::TrainedMpe given = rl::train_mpe(s.mpe, text, motions, arbitrary);
  CHECK(given.lambda_m == 2 * chosen.lambda_m);
  CHECK(given.range.start == chosen.range.start);
  const int task = tw::task_index("reach the blue block");
  const std::vector<tw::World> frames = tw::run_task(task, 3).frames;
  const auto a = rl::potential_curve(*rl::victor_reward<victor::Hierarchical>(chosen, s.mpe, task, 1), frames, task,
                                     {s.frame});
  const auto b = rl::potential_curve(*rl::victor_reward<victor::Hierarchical>(given, s.mpe, task, 1), frames, task,
                                     {s.frame});
  REQUIRE(a.size() == b.size());
  for (std::size_t t = 0; t < a.size(); ++t) CHECK(b[t] >= a[t] - 1e-4);  // 1 - d / lambda_m, never less
  CHECK(a != b);
}

// MpeSettings::held_out_range: the range the bars and CalibratedProgress read is measured on the held-out motion
// videos, the same MPE and lambda_m (chosen from the training range) either way.
TEST_CASE("train_victor measures the progress range on the held-out videos when asked", "[experiment]") {
  rl::ZooSettings s = tiny_zoo();
  const auto schema = victor::schemas::paper_sim();
  const rl::VideoSet motions = rl::motion_videos(*schema, s.per_motion, {s.frame}, 1);
  const rl::VideoSet held_out = rl::motion_videos(*schema, 3, {s.frame}, 3);
  const rl::VideoSet arbitrary = rl::arbitrary_videos(*schema, s.arbitrary, s.arbitrary_length, {s.frame}, 2);
  const victor::Matrix text = victor::motion_text_table(*schema, s.mpe.text);
  const rl::TrainedMpe trained = rl::train_victor(s.mpe, 0, motions, arbitrary, held_out);
  CHECK(trained.range.videos == std::vector<int>(schema->motions.size(), s.per_motion));
  s.mpe.held_out_range = true;
  const rl::TrainedMpe measured = rl::train_victor(s.mpe, 0, motions, arbitrary, held_out);
  CHECK(measured.range.videos == std::vector<int>(schema->motions.size(), 3));
  const victor::ProgressRange expected =
      victor::measure_progress_range(measured.model, text, std::span<const victor::TrainingVideo>(held_out.videos));
  CHECK(measured.range.start == expected.start);
  CHECK(measured.range.end == expected.end);
  CHECK(measured.range.start != trained.range.start);
  CHECK(measured.lambda_m == trained.lambda_m);
  CHECK(measured.concordance == trained.concordance);  // the same MPE
}

// MpeSettings::calibrated_progress: the same MPE, with each motion's progress read on its own training range
// (CalibratedProgress) instead of WellPosedProgress{lambda_m}; stage and motion are read alike, so the potentials
// (lambda_m = 36 per motion, Hierarchical) differ by less than one motion.
TEST_CASE("victor reads progress on each motion's range when calibrated", "[experiment]") {
  rl::ZooSettings s = tiny_zoo();
  const auto schema = victor::schemas::paper_sim();
  const rl::VideoSet motions = rl::motion_videos(*schema, s.per_motion, {s.frame}, 1);
  const rl::VideoSet arbitrary = rl::arbitrary_videos(*schema, s.arbitrary, s.arbitrary_length, {s.frame}, 2);
  rl::TrainedMpe mpe = rl::train_mpe(s.mpe, victor::motion_text_table(*schema, s.mpe.text), motions, arbitrary);
  const auto all_motions = schema->motions.size();
  REQUIRE(mpe.range.videos == std::vector<int>(all_motions, s.per_motion));  // measured on every training video
  // 5 steps do not separate every motion's start from its end: a range a trained MPE would have.
  mpe.range.start.assign(all_motions, double(mpe.lambda_m));
  mpe.range.end.assign(all_motions, double(mpe.lambda_m) / 2);
  const int task = tw::task_index("reach the blue block");
  const std::vector<tw::World> frames = tw::run_task(task, 3).frames;
  const tw::FrameFormat frame{s.frame};
  const auto a =
      rl::potential_curve(*rl::victor_reward<victor::Hierarchical>(mpe, s.mpe, task, 1), frames, task, frame);
  s.mpe.calibrated_progress = 1;
  const auto b =
      rl::potential_curve(*rl::victor_reward<victor::Hierarchical>(mpe, s.mpe, task, 1), frames, task, frame);
  REQUIRE(a.size() == b.size());
  double apart = 0;
  for (std::size_t t = 0; t < a.size(); ++t) {
    CHECK(std::abs(a[t] - b[t]) <= 36 + 1e-4);
    apart = std::max(apart, std::abs(a[t] - b[t]));
  }
  CHECK(apart > 1e-3);
  // Calibrating only the task's motion reads as calibrating all; only another motion, as the paper's rule.
  for (const auto& [motion, expected] : {std::pair{"reach the blue block", &b}, {"lift the grasped blue block", &a}}) {
    INFO(motion);
    s.mpe.calibrated_motions = {schema->motion_index(motion)};
    CHECK(rl::potential_curve(*rl::victor_reward<victor::Hierarchical>(mpe, s.mpe, task, 1), frames, task, frame) ==
          *expected);
  }
  s.mpe.calibrated_motions = {victor::MotionId(all_motions)};
  CHECK_THROWS_WITH(rl::victor_reward<victor::Hierarchical>(mpe, s.mpe, task, 1),
                    Catch::Contains("calibrated motion 15 is outside the 15 motions"));
  s.mpe.calibrated_motions.clear();
  // A motion whose videos do not come nearer its text cannot be calibrated: refused by name.
  rl::TrainedMpe flat = mpe;
  flat.range.end[4] = flat.range.start[4] + 1;
  const std::string flat_motion = "motion 4 (\"" + victor::schemas::paper_sim()->motions[4] + "\") starts at";
  CHECK_THROWS_WITH(rl::victor_reward<victor::Hierarchical>(flat, s.mpe, task, 1), Catch::Contains(flat_motion));
  // The bars of advance_progress are read off the same range, and refuse the flat motion too.
  s.mpe.calibrated_progress = 0;
  s.mpe.selection.in_order = true;
  s.mpe.advance_progress = 0.8f;
  CHECK_NOTHROW(rl::victor_reward<victor::Hierarchical>(mpe, s.mpe, task, 1));
  CHECK_THROWS_WITH(rl::victor_reward<victor::Hierarchical>(flat, s.mpe, task, 1),
                    Catch::Contains(flat_motion));
}

namespace {
// A reward function that gives every environment the same reward and potential, and records its calls.
struct ConstantReward final : rl::RewardFunction {
  ConstantReward(float r, float phi, bool frames, bool motion) : r(r), phi(phi), frames(frames), motion(motion) {}
  bool needs_frames() const override { return frames; }
  bool needs_motion() const override { return motion; }
  void begin(std::size_t n) override { envs = n; }
  void reset(std::size_t i, const victor::Observation&) override { last_reset = int(i); }
  void step(std::span<const victor::Observation>, std::span<float> reward, std::span<float> potential) override {
    std::fill(reward.begin(), reward.end(), r);
    std::fill(potential.begin(), potential.end(), phi);
  }
  float r, phi;
  bool frames, motion;
  std::size_t envs = 0;
  int last_reset = -1;
};

// A baseline's potential that reads 1, 2, 3, ... at its successive calls.
struct CountingPotential final : rl::ShapedPotential {
  void raw_potentials(std::span<const victor::Observation>, std::span<float> out, std::size_t) override {
    for (auto& v : out) v = ++calls;
  }
  float calls = 0;
};
}  // namespace

TEST_CASE("a baseline's potential is shaped with gamma 1 by default, or the one it is given", "[experiment]") {
  for (const float gamma : {1.f, 0.5f}) {
    INFO("gamma " << gamma);
    CountingPotential p;
    if (gamma != 1.f) p.shape_with(gamma);
    p.begin(1);
    p.reset(0, victor::Observation{});  // phi(o_0) = 1
    const victor::Observation obs;
    float r = 0, phi = 0;
    p.step(std::span<const victor::Observation>(&obs, 1), std::span<float>(&r, 1), std::span<float>(&phi, 1));
    CHECK(phi == 2);
    CHECK(r == Approx(gamma * 2 - 1));
  }
}

TEST_CASE("MeanReward gives the mean reward and potential of its members and what any of them needs", "[experiment]") {
  auto a = std::make_shared<ConstantReward>(1.f, 0.25f, false, false);
  auto b = std::make_shared<ConstantReward>(-0.5f, 0.75f, true, false);
  rl::MeanReward mean({a, b});
  CHECK(mean.needs_frames());
  CHECK_FALSE(mean.needs_motion());
  CHECK(rl::MeanReward({a, std::make_shared<ConstantReward>(0.f, 0.f, false, true)}).needs_motion());
  mean.begin(3);
  mean.reset(2, victor::Observation{});
  CHECK(a->envs == 3);
  CHECK(b->last_reset == 2);
  const std::vector<victor::Observation> obs(3);
  std::vector<float> reward(3, 9.f), potential(3, 9.f);
  mean.step(obs, reward, potential);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(reward[i] == Approx(0.25));
    CHECK(potential[i] == Approx(0.5));
  }
  CHECK_THROWS_WITH(rl::MeanReward({}), Catch::Contains("no member"));
}

// TaskEnvConfig::success_bonus (ExperimentSettings::success_bonus, --success-bonus): the sparse success signal is
// added to the reward function's reward on the step an episode succeeds, and on no other.
TEST_CASE("TaskEnv pays its success bonus on the step an episode succeeds", "[experiment]") {
  const int task = tw::task_index("reach the blue block");
  for (const float bonus : {1.f, 36.f}) {
    INFO("bonus " << bonus);
    rl::TaskEnv env({.task = task, .envs = 2, .horizon = 200, .success_bonus = bonus, .seed = 3},
                    std::make_shared<ConstantReward>(0.25f, 0.f, false, false));
    victor::nn::Mat<float> obs;
    env.reset(obs);
    std::vector<int> successes(env.size(), 0), paid(env.size(), 0);
    rl::VecStep step;
    for (int t = 0; t < 200 && *std::min_element(successes.begin(), successes.end()) == 0; ++t) {
      std::vector<int> actions(env.size());
      for (std::size_t i = 0; i < env.size(); ++i) {  // along the largest axis of block - gripper
        const tw::Vec3 d = env.world(i).block() - env.world(i).gripper();
        const double a[3] = {d.x, d.y, d.z};
        const auto shorter = [](double u, double v) { return std::abs(u) < std::abs(v); };
        const int axis = int(std::max_element(a, a + 3, shorter) - a);
        actions[i] = 2 * axis + (a[axis] < 0);  // move_x_pos, move_x_neg, move_y_pos, ...
      }
      env.step(actions, step);
      for (std::size_t i = 0; i < env.size(); ++i) {
        successes[i] += step.success[i];
        CHECK(bool(step.terminated[i]) == bool(step.success[i]));
        paid[i] += step.reward[i] == Approx(0.25f + bonus);
        CHECK(step.reward[i] == Approx(step.success[i] ? 0.25f + bonus : 0.25f));
      }
    }
    for (int n : successes) CHECK(n >= 1);  // each environment reached the block
    CHECK(paid == successes);
  }
}

TEST_CASE("OracleWatch gives its reward's reward and potential unchanged and the oracle's potential beside them",
          "[experiment]") {
  auto own = std::make_shared<ConstantReward>(0.5f, 0.25f, true, false);
  auto oracle = std::make_shared<ConstantReward>(-1.f, 0.75f, false, true);
  rl::OracleWatch watch(own, oracle);
  CHECK(watch.needs_frames());  // the reward's needs
  CHECK(watch.needs_motion());  // and the oracle's annotation
  watch.begin(2);
  watch.reset(1, victor::Observation{});
  CHECK(own->envs == 2);
  CHECK(oracle->last_reset == 1);
  const std::vector<victor::Observation> obs(2);
  std::vector<float> reward(2, 9.f), potential(2, 9.f);
  watch.step(obs, reward, potential);
  CHECK(reward == std::vector<float>{0.5f, 0.5f});
  CHECK(potential == std::vector<float>{0.25f, 0.25f});
  CHECK(std::vector<float>(watch.oracle_potentials().begin(), watch.oracle_potentials().end()) ==
        std::vector<float>{0.75f, 0.75f});
  CHECK_THROWS_WITH(rl::OracleWatch(nullptr, oracle), Catch::Contains("required"));
}

TEST_CASE("the Table 8 budgets and the reward names are those of the paper", "[experiment]") {
  CHECK(rl::table8_budget(tw::task_index("reach the blue block")) == 30000);
  CHECK(rl::table8_budget(tw::task_index("open the box then open the light then open the drawer then reach the blue block")) == 500000);
  CHECK_THROWS_AS(rl::table8_budget(11), victor::schema_error);
  CHECK(rl::reward_names().size() == 11);
}

TEST_CASE("the stage reward's potential rises stage by stage along an expert video", "[experiment]") {
  const int task = tw::task_index("open the drawer then open the light");
  const auto reward = rl::RewardZoo(rl::ZooSettings{}, {"stage"}, nullptr).make("stage", task);
  const std::vector<double> phi = rl::potential_curve(*reward, tw::run_task(task, 3).frames, task, {32});
  CHECK(phi.front() == 0);
  CHECK(phi.back() == Approx(1));
  CHECK(std::is_sorted(phi.begin(), phi.end()));
  CHECK(std::find(phi.begin(), phi.end(), 0.5f) != phi.end());  // the middle stage is seen
}

// ZooSettings::shaping_gamma reaches the reward models' shaping: r_t = gamma * phi(o_t) - phi(o_{t-1}).
TEST_CASE("the zoo's rewards are shaped with its gamma", "[experiment]") {
  rl::ZooSettings s;
  s.shaping_gamma = 0.9f;
  const int task = tw::task_index("open the drawer then open the light");
  const std::vector<tw::World> frames = tw::run_task(task, 3).frames;
  for (const std::string name : {"stage", "victor-oracle"}) {
    INFO(name);
    const auto reward = rl::RewardZoo(s, {name}, nullptr).make(name, task);
    rl::WorldObserver observer(tw::FrameFormat{s.frame});
    victor::Observation obs;
    reward->begin(1);
    observer.observe(frames.front(), task, false, *reward, obs);
    reward->reset(0, obs);
    float r = 0, phi = 0, last = 0;
    int rising = 0;
    for (std::size_t t = 0; t < frames.size(); ++t) {
      observer.observe(frames[t], task, tw::task_success(task, frames[t]), *reward, obs);
      reward->step(std::span<const victor::Observation>(&obs, 1), std::span<float>(&r, 1), std::span<float>(&phi, 1));
      if (t > 0) CHECK(r == Approx(0.9f * phi - last).margin(1e-6));
      rising += t > 0 && phi > last;
      last = phi;
    }
    CHECK(rising > 0);
  }
}

// The ceiling reward: the core's OracleVictor on the toy world's geometric motion annotation. Along
// expert videos (which the annotation never saw: the experts label their own frames) its potential
// must climb from low to the goal's 1 with only small dips, e.g. where an approach curves.
TEST_CASE("the oracle VICtoR potential climbs along the expert video of every task", "[experiment]") {
  const rl::RewardZoo zoo(rl::ZooSettings{}, {"victor-oracle"}, nullptr);
  CHECK(zoo.make("victor-oracle", 0)->needs_motion());  // so environments annotate its observations
  CHECK_FALSE(zoo.make("sparse", 0)->needs_motion());
  CHECK_FALSE(zoo.make("stage", 0)->needs_motion());  // StageOnly reads no motion: nothing to annotate
  for (int task = 0; task < tw::task_count; ++task)
    for (std::uint64_t seed : {3, 4}) {
      INFO(tw::task_names[std::size_t(task)] << ", expert seed " << seed);
      const tw::Rollout demo = tw::run_task(task, seed);
      REQUIRE(demo.success);
      const auto reward = zoo.make("victor-oracle", task);
      const std::vector<double> phi = rl::potential_curve(*reward, demo.frames, task, {32});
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
