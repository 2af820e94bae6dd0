// The victor-toyworld command: exit codes (2 usage, 1 unknown task or failure, 0 success) and its
// outputs (a readable dataset, PNG frames and a contact sheet, a learned reward model and its metrics).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>

#include <nlohmann/json.hpp>

#include "dataset.hpp"
#include "learned_reward.hpp"
#include "support/checkpoint_metadata.hpp"
#include "support/toyworld_cli.hpp"
#include "victor/io/image_io.hpp"
#include "victor/io/safetensors.hpp"
#include "victor/motion/text_table.hpp"
#include "victor/motion/validation.hpp"

namespace fs = std::filesystem;

namespace {
using victor::test::refused;
using victor::test::run_toyworld;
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

// Each refusal says what it refuses on its first line.
TEST_CASE("wrong arguments exit with 2, an unknown task with 1", "[toyworld][cli]") {
  refused("", 2, "usage: victor-toyworld <command>");
  refused("no-such-command", 2, "unknown command \"no-such-command\"");
  CHECK(run_toyworld("--help") == 0);
  CHECK(run_toyworld("render --help") == 0);
  refused("render --out " + scratch("r").string(), 2, "one of --task and --motion");
  refused("render --task 'open the drawer' --out", 2, "option --out needs a value");
  refused("render --task 'open the drawer' --out x --size big", 2,
          "--size expects a number in [16, 1024], got \"big\"");
  refused("render --task 'open the drawer' --out x --frobnicate 1", 2, "unknown argument \"--frobnicate\"");
  refused("make-dataset --per-motion 3", 2, "missing option --out");
  refused("make-dataset --out x --size 2", 2, "--size expects a number in [8, 1024], got \"2\"");
  refused("make-dataset --out x --views 3", 2, "--views expects a number in [1, 2], got \"3\"");
  refused("render --task 'open the drawer' --out x --views 0", 2, "--views expects a number in [1, 2], got \"0\"");
  refused("render --task 'open the drawer' --motion 'pull the drawer out' --out x", 2,
          "exactly one of --task and --motion");
  refused("render --task 'open the fridge' --out " + scratch("r").string(), 1,
          "unknown task \"open the fridge\"; known tasks: \"reach");
  refused("render --motion 'yank the drawer' --out " + scratch("r").string(), 1, "unknown motion \"yank the drawer\"");
}

TEST_CASE("render writes the frames and a contact sheet", "[toyworld][cli]") {
  const fs::path out = scratch("render");
  REQUIRE(run_toyworld("render --task 'open the drawer then open the light' --size 64 --out " + out.string()) == 0);
  const victor::Image sheet = victor::io::load_image(out / "contact_sheet.png");
  CHECK(sheet.width >= 64 * 2);
  const victor::Image first = victor::io::load_image(out / "frame_0000.png");
  CHECK((first.width == 64 && first.height == 64));
  const fs::path two = scratch("render-views");  // --views 2: the two cameras' views stacked
  REQUIRE(run_toyworld("render --task 'open the drawer' --size 32 --views 2 --out " + two.string()) == 0);
  const victor::Image stacked = victor::io::load_image(two / "frame_0000.png");
  CHECK((stacked.width == 32 && stacked.height == 64));
}

TEST_CASE("render shows one motion from a random start", "[toyworld][cli]") {
  const fs::path out = scratch("motion");
  REQUIRE(run_toyworld("render --motion 'slide the box holder forward' --size 48 --seed 4 --out " + out.string()) == 0);
  CHECK(fs::exists(out / "contact_sheet.png"));
  CHECK(fs::exists(out / "frame_0001.png"));
}

TEST_CASE("make-dataset writes a dataset the reader opens", "[toyworld][cli]") {
  const fs::path out = scratch("data");
  REQUIRE(run_toyworld("make-dataset --per-motion 2 --per-task 1 --arbitrary 2 --per-misordered 1 --size 32 --seed 3 "
                       "--out " + out.string()) == 0);
  CHECK(fs::exists(out / "manifest.json"));
  const victor::toyworld::DatasetReader r(out, victor::toyworld::Split::train);
  CHECK(r.episode_count() > 0);
  CHECK(r.width() == 32);
}

// train-reward's MPE reads frames at the dataset's size, as experiment's --frame-size: a 48-pixel dataset gives a
// 48-pixel encoder input in the checkpoint (the default is 64), which eval-reward then reads. Frame sizes the
// MPE does not train at are refused before anything is written.
TEST_CASE("train-reward trains the MPE at the dataset's frame size", "[toyworld][cli]") {
  const fs::path data = scratch("size-data"), model = scratch("size-model.safetensors");
  const std::string tiny = "make-dataset --per-motion 2 --per-task 1 --arbitrary 2 --per-misordered 1 --seed 3 ";
  REQUIRE(run_toyworld(tiny + "--size 48 --out " + data.string()) == 0);
  REQUIRE(run_toyworld("train-reward --data " + data.string() + " --out " + model.string() +
                       " --steps 2 --state-steps 2") == 0);
  const auto f = victor::safetensors::open(model);
  CHECK(nlohmann::json::parse(f.metadata().at("mpe.encoder"))["input"] == 48);
  CHECK(run_toyworld("eval-reward --data " + data.string() + " --model " + model.string()) == 0);

  // A dataset of two camera views (make-dataset --views 2): the MPE reads the 48 x 96 frames whole, here with the
  // spatial softmax's keypoints too.
  const fs::path two = scratch("size-data-views"), two_model = scratch("size-model-views.safetensors");
  REQUIRE(run_toyworld(tiny + "--size 48 --views 2 --out " + two.string()) == 0);
  REQUIRE(run_toyworld("train-reward --data " + two.string() + " --out " + two_model.string() +
                       " --steps 2 --state-steps 2 --keypoints") == 0);
  const auto two_file = victor::safetensors::open(two_model);
  const auto encoder = nlohmann::json::parse(two_file.metadata().at("mpe.encoder"));
  CHECK(encoder["input"] == 48);
  CHECK(encoder["input_height"] == 96);
  CHECK(encoder["keypoints"] == true);
  CHECK(two_file.contains("mpe.encoder.keypoints.gain"));
  CHECK(run_toyworld("eval-reward --data " + two.string() + " --model " + two_model.string()) == 0);

  // --resume continues a model on frames it reads, and refuses a dataset or options its MPE does not fit,
  // naming both, before anything is written.
  const fs::path resumed = scratch("size-model-resumed.safetensors");
  REQUIRE(run_toyworld("train-reward --data " + two.string() + " --out " + resumed.string() + " --resume " +
                       two_model.string() + " --steps 4 --keypoints") == 0);
  CHECK(victor::safetensors::open(resumed).metadata().at("mpe.adam.step") == "4");  // 2 steps, then 2 more
  const fs::path unresumed = scratch("size-model-unresumed.safetensors");
  refused("train-reward --data " + data.string() + " --out " + unresumed.string() + " --resume " +
              two_model.string() + " --steps 4 --keypoints",
          2, "reads 48x96 frames with keypoints, but dataset '" + data.string() + "' with these options needs 48x48");
  refused("train-reward --data " + two.string() + " --out " + unresumed.string() + " --resume " + two_model.string() +
              " --steps 4",
          2, "needs 48x96 frames without keypoints");
  CHECK_FALSE(fs::exists(unresumed));

  const fs::path small = scratch("size-data-24"), unwritten = scratch("size-refused.safetensors");
  REQUIRE(run_toyworld(tiny + "--size 24 --out " + small.string()) == 0);
  refused("train-reward --data " + small.string() + " --out " + unwritten.string() + " --steps 2", 1,
          "frames are 24x24");
  CHECK_FALSE(fs::exists(unwritten));
}

// The learned reward's two commands share a dataset with one validation episode of each kind (episode i is
// validation when i % 10 == 9) and a model trained on it for three steps, made once per test process; the
// cases below split their readings so that none runs long under the sanitizers.
namespace {
struct TinyLearned {
  fs::path data, model;
};
const TinyLearned& tiny_learned() {
  static const TinyLearned made = [] {
    const TinyLearned t{scratch("learn-data"), scratch("learn-model.safetensors")};
    REQUIRE(run_toyworld("make-dataset --per-motion 10 --per-task 10 --arbitrary 10 --per-misordered 10 --seed 5 "
                         "--out " + t.data.string()) == 0);
    REQUIRE(run_toyworld("train-reward --data " + t.data.string() + " --out " + t.model.string() +
                         " --steps 3 --state-steps 3") == 0);
    return t;
  }();
  return made;
}

// The eval-reward command line on the tiny dataset, up to its model.
std::string eval_command() { return "eval-reward --data " + tiny_learned().data.string() + " --model "; }

// eval-reward's report (its standard output) on `model` with `options`; the command must succeed.
nlohmann::json evaluated(const fs::path& model, const std::string& options) {
  const auto r = victor::test::run_shell(victor::test::toyworld_command(eval_command() + model.string() + options));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(r.out);
}

// The tiny model, as `name`, with a progress range planted where every motion closes from distance `start` to
// `end`.
fs::path planted_model(const std::string& name, double start, double end) {
  const fs::path ranged = scratch(name);
  if (fs::exists(ranged)) return ranged;
  fs::copy_file(tiny_learned().model, ranged);
  const auto stored = victor::safetensors::open(ranged).metadata().at("progress_range");
  const std::size_t motions = nlohmann::json::parse(stored)["start"].size();
  const nlohmann::json planted = {{"start", std::vector<double>(motions, start)},
                                  {"end", std::vector<double>(motions, end)},
                                  {"videos", std::vector<int>(motions, 9)}};
  victor::test::set_metadata(ranged, "progress_range", planted.dump());
  return ranged;
}

// The tiny model with every motion closing from distance 20 to 5: three training steps leave its own range
// ill-posed (each motion ends about where it starts).
fs::path ranged_model() { return planted_model("learn-ranged.safetensors", 20, 5); }
}  // namespace

// train-reward writes a model eval-reward reads, and eval-reward prints every documented metric in its range.
TEST_CASE("train-reward and eval-reward run end to end on a tiny dataset", "[toyworld][cli]") {
  const auto j = evaluated(tiny_learned().model, " --hold-margin 6");
  for (const char* key : {"motion_accuracy", "motion_accuracy_per_frame", "motion_accuracy_in_tasks",
                          "motion_rejection", "arbitrary_rejection", "state_accuracy", "potential_spearman_median"}) {
    INFO(key);
    REQUIRE(j.contains(key));
    CHECK(double(j[key]) >= (std::string(key) == "potential_spearman_median" ? -1.0 : 0.0));
    CHECK(double(j[key]) <= 1.0);
  }
  CHECK(j["misordered_stage_advances"] <= j["misordered_videos"]);
  CHECK(int(j["misordered_videos"]) > 0);
  CHECK(int(j["motion_frames"]) > 0);
  CHECK(j["split"] == "validation");
  for (const auto& m : j["state_hold_margins"]) CHECK(double(m) == 6.0);  // --hold-margin overrides the tuned ones
  CHECK(int(j["context_lag"]) > 0);      // the toy world's default heads see a motion context ...
  CHECK(j["progress_context"] == true);  // ... on both heads
  CHECK(j["in_order"] == false);         // the paper's per-frame argmax may read any candidate
  CHECK(j["calibrated_progress"] == 0.0);  // the paper's reading of progress
  // train-reward chooses lambda_m from its model's progress range (choose_lambda_m), not Table 14's 36.
  CHECK(double(j["lambda_m"]) > 0);
  CHECK(double(j["lambda_m"]) != Approx(36.0));
  // ... from the progress range it stores: lambda_m is the largest mean start distance over the motions.
  REQUIRE(j["progress_range"].is_object());
  double widest = 0;
  for (const auto& [motion, r] : j["progress_range"].items()) {
    INFO(motion);
    if (int(r["videos"]) == 0) continue;
    CHECK(double(r["end"]) >= 0);
    widest = std::max(widest, double(r["start"]));
  }
  CHECK(float(widest) == Approx(double(j["lambda_m"])));
  CHECK(run_toyworld(eval_command() + tiny_learned().model.string() + " --split train --stickiness 0.6") == 0);
}

// Progress read on each motion's range instead (CalibratedProgress): the tiny model's ill-posed range is refused;
// the planted one is read, and changes phi along the task videos but not the motion or the stage.
TEST_CASE("eval-reward reads progress on each motion's range with --calibrated-progress", "[toyworld][cli]") {
  const std::string eval = eval_command();
  refused(eval + tiny_learned().model.string() + " --calibrated-progress 0.8", 1,
          "progress range: motion 0 (\"reach the open drawer holder top\") starts at distance");
  const auto j = evaluated(tiny_learned().model, " --hold-margin 6");
  const auto c = evaluated(ranged_model(), " --hold-margin 6 --calibrated-progress 0.8");
  CHECK(double(c["calibrated_progress"]) == Approx(0.8));
  CHECK(c["motion_accuracy"] == j["motion_accuracy"]);
  CHECK(c["state_accuracy"] == j["state_accuracy"]);
  CHECK(c["potential_spearman_per_task"] != j["potential_spearman_per_task"]);
  refused(eval + ranged_model().string() + " --calibrated-progress 1.5", 2, "--calibrated-progress expects");
  refused(eval + ranged_model().string() + " --calibrated-progress -0.2", 2, "--calibrated-progress expects");
}

// --held-out-range: the same training (same seed and steps) stores the range of the validation split's motion
// videos instead of the train split's, and the lambda_m of the training range.
TEST_CASE("train-reward measures the stored progress range on the validation split with --held-out-range",
          "[toyworld][cli]") {
  const fs::path held = scratch("learn-held-out.safetensors");
  REQUIRE(run_toyworld("train-reward --data " + tiny_learned().data.string() + " --out " + held.string() +
                       " --steps 3 --state-steps 3 --held-out-range") == 0);
  const auto trained = victor::safetensors::open(tiny_learned().model).metadata();
  const auto measured = victor::safetensors::open(held).metadata();
  CHECK(measured.at("lambda_m") == trained.at("lambda_m"));
  const auto videos = [](const std::string& range) {
    const auto parsed = nlohmann::json::parse(range);
    int n = 0;
    for (const auto& v : parsed["videos"]) n += int(v);
    return n;
  };
  // 10 episodes per motion, of which episode i % 10 == 9 is validation: about a tenth of the videos.
  const int train_videos = videos(trained.at("progress_range")), held_videos = videos(measured.at("progress_range"));
  CHECK(held_videos > 0);
  CHECK(held_videos * 5 < train_videos);
  CHECK(evaluated(held, "")["progress_range"].is_object());  // eval-reward reads it, unmeasured motions as null

  // 2 episodes per motion put none in the validation split: nothing to measure the range on, refused before
  // training, and nothing written.
  const fs::path few = scratch("held-out-few"), unwritten = scratch("held-out-refused.safetensors");
  REQUIRE(run_toyworld("make-dataset --per-motion 2 --per-task 1 --arbitrary 2 --per-misordered 1 --size 32 --seed 3 "
                       "--out " + few.string()) == 0);
  refused("train-reward --data " + few.string() + " --out " + unwritten.string() + " --steps 2 --held-out-range", 1,
          "dataset '" + few.string() + "': --held-out-range needs motion videos in the validation split, found none");
  CHECK_FALSE(fs::exists(unwritten));
}

// How far each motion is read along its range in the task videos: the nearest distance d of a segment is read
// as (start - d) / (start - end), so two planted ranges give readings related by that map, and the reading is the
// model's, whatever the selection rule; the advance bar's share of segments falls as the bar rises.
TEST_CASE("eval-reward reports how far each motion is read along its range in the task videos", "[toyworld][cli]") {
  const auto near = evaluated(ranged_model(), "")["progress_reached_in_tasks"];
  const auto wide = evaluated(planted_model("learn-ranged-wide.safetensors", 30, 10), "")["progress_reached_in_tasks"];
  REQUIRE(near.is_object());
  REQUIRE(near.size() > 3);
  REQUIRE(near.size() == wide.size());
  const auto rewidened = [](double r) { return (30 - (20 - 15 * r)) / 20; };  // d = 20 - 15 r, read on 30 to 10
  for (const auto& [motion, m] : near.items()) {
    INFO(motion);
    REQUIRE(wide.contains(motion));
    CHECK(int(m["segments"]) > 0);
    CHECK(double(m["min"]) <= double(m["median"]));
    CHECK(double(wide[motion]["median"]) == Approx(rewidened(double(m["median"]))));
    CHECK(double(wide[motion]["min"]) == Approx(rewidened(double(m["min"]))));
    for (const auto& [task, r] : m["per_task"].items())
      CHECK(double(wide[motion]["per_task"][task]) == Approx(rewidened(double(r))));
    CHECK_FALSE(m.contains("advance_bar_met"));
  }
  const std::string barred = " --in-order-motions --advance-progress ";
  const auto low = evaluated(ranged_model(), barred + "0.2")["progress_reached_in_tasks"];
  const auto high = evaluated(ranged_model(), barred + "0.9")["progress_reached_in_tasks"];
  for (const auto& [motion, m] : near.items()) {
    INFO(motion);
    CHECK(low[motion]["median"] == m["median"]);  // in order or not, the same embeddings
    const double met = double(low[motion]["advance_bar_met"]), met_high = double(high[motion]["advance_bar_met"]);
    CHECK(met <= 1.0);
    CHECK(met_high >= 0.0);
    CHECK(met >= met_high);
    if (double(m["min"]) >= 0.2) CHECK(met == 1.0);          // every segment meets a bar at or below the least
    if (double(m["median"]) < 0.9) CHECK(met_high <= 0.5);  // the lower half of the segments stops short of it
  }
}

// The paper's single-frame heads train and evaluate too, here with the to-go progress anchor and the progress
// contrast; so does the context on the motion head alone.
TEST_CASE("train-reward trains the single-frame heads and the motion head's context alone", "[toyworld][cli]") {
  const std::string data = tiny_learned().data.string();
  const fs::path single = scratch("learn-single.safetensors");
  REQUIRE(run_toyworld("train-reward --data " + data + " --out " + single.string() +
              " --steps 3 --state-steps 3 --context-lag 0 --anchor 1 --anchor-to-go --progress-contrast 1"
              " --neighbour-negatives 0.5") == 0);
  CHECK(evaluated(single, "")["context_lag"] == 0);
  // The context on the motion head alone: the progress head keeps the single frame; it needs a lag.
  const fs::path motion_only = scratch("learn-motion-only.safetensors");
  REQUIRE(run_toyworld("train-reward --data " + data + " --out " + motion_only.string() +
              " --steps 3 --state-steps 3 --motion-context-only") == 0);
  const auto motion_json = evaluated(motion_only, "");
  CHECK(int(motion_json["context_lag"]) > 0);
  CHECK(motion_json["progress_context"] == false);
  const std::string train = "train-reward --data " + data + " --out " + single.string();
  refused(train + " --context-lag -1", 2, "--context-lag expects");
  refused(train + " --context-lag 0 --motion-context-only", 2, "--motion-context-only needs a motion context");
  refused(train + " --anchor -1", 2, "--anchor expects");
  refused(train + " --anchor heavy", 2, "got \"heavy\"");
  refused(train + " --progress-contrast -2", 2, "--progress-contrast expects");
  refused(train + " --neighbour-negatives 2", 2, "--neighbour-negatives expects");
  refused(train + " --anchor-to-go", 2, "it needs --anchor W");  // no anchor by default
  refused(train + " --anchor-elapsed", 2, "--anchor-elapsed sets the progress anchor's target");
  refused(train + " --anchor 1 --anchor-to-go --anchor-elapsed", 2, "are two targets of the progress anchor");
}

// --in-order-motions reads the motions in the task's order; the bars of --advance-progress (and
// --lapse-progress) come from the progress range: refused on the tiny model's ill-posed one, read on the planted
// one.
TEST_CASE("eval-reward reads the motions in order with --in-order-motions", "[toyworld][cli]") {
  const std::string eval = eval_command(), model = tiny_learned().model.string();
  const auto ordered = evaluated(tiny_learned().model, " --in-order-motions");
  CHECK(ordered["in_order"] == true);
  CHECK(ordered["advance_progress"] == 0);
  refused(eval + model + " --in-order-motions --advance-progress 0.8", 1,
          "progress range: motion 0 (\"reach the open drawer holder top\") starts at");
  const auto barred = evaluated(ranged_model(), " --in-order-motions --advance-progress 0.8");
  CHECK(barred["advance_progress"].get<float>() == 0.8f);
  CHECK(barred["lapse_progress"] == 0);  // once met, met
  // --lapse-progress L: only with --advance-progress P, and below it.
  const std::string lapsing = " --in-order-motions --advance-progress 0.8 --lapse-progress ";
  CHECK(evaluated(ranged_model(), lapsing + "0.4")["lapse_progress"].get<float>() == 0.4f);
  refused(eval + ranged_model().string() + lapsing + "0.8", 2, "--lapse-progress expects L in (0, 0.8");
  refused(eval + ranged_model().string() + " --in-order-motions --lapse-progress 0.4", 2, "needs --advance-progress P");
  refused(eval + model + " --advance-progress 0.8", 2, "needs --in-order-motions");
  refused(eval + model + " --in-order-motions --advance-progress 0", 2, "--advance-progress expects");
  refused(eval + model + " --in-order-motions 1", 2, "unknown argument \"1\"");  // a switch takes no value
}

// eval-reward's "motion_videos": the scores experiment's --mpe-candidates chooses by, on the split's motion videos,
// as victor/motion/validation.hpp computes them for the same MPE and videos; and --curves, phi along the split's
// task videos, one panel per task, as a PNG. A small dataset (3 videos a motion, 1 a task, all in the train
// split) keeps both cheap under the sanitizers.
TEST_CASE("eval-reward scores the split's motion videos as experiment scores MPEs and draws phi with --curves",
          "[toyworld][cli]") {
  namespace tw = victor::toyworld;
  const auto schema = victor::schemas::paper_sim();
  const fs::path data = scratch("learn-data-few"), png = scratch("learn-curves.png");
  REQUIRE(run_toyworld("make-dataset --per-motion 3 --per-task 1 --arbitrary 2 --per-misordered 1 --seed 3 --out " +
                       data.string()) == 0);
  fs::remove(png);
  const std::string eval = "eval-reward --data " + data.string() + " --model " + tiny_learned().model.string();
  const auto r =
      victor::test::run_shell(victor::test::toyworld_command(eval + " --split train --curves " + png.string()));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto report = nlohmann::json::parse(r.out);
  const auto j = report["motion_videos"];
  const tw::LearnedReward model = tw::LearnedReward::load(tiny_learned().model, *schema);
  const tw::DatasetReader train(data, tw::Split::train);
  const auto videos = tw::episode_videos(train, tw::EpisodeKind::motion, tw::SchemaMap(*schema));
  REQUIRE(videos.size() == 3 * schema->motions.size());
  const victor::Matrix text = victor::motion_text_table(*schema, model.text);
  const auto scores = victor::progress_scores(model.mpe, text, videos);
  for (const auto& [key, per_motion, mean] :
       {std::tuple{"progress_falls", scores.falls.per_motion, scores.falls.mean},
        std::tuple{"progress_concordance", scores.concordance.per_motion, scores.concordance.mean}}) {
    INFO(key);
    CHECK(j[key]["mean"].get<double>() == Approx(mean).epsilon(1e-12));
    REQUIRE(j[key]["per_motion"].size() == schema->motions.size());
    for (std::size_t b = 0; b < schema->motions.size(); ++b) {
      INFO(schema->motions[b]);
      CHECK(j[key]["per_motion"][schema->motions[b]].get<double>() == Approx(per_motion[b]).epsilon(1e-12));
    }
  }
  CHECK(j["progress_falls"]["mean"].get<double>() >= 0);
  CHECK(j["progress_falls"]["mean"].get<double>() <= 1);

  const victor::Image figure = victor::io::load_image(png);
  const std::size_t tasks = report["potential_spearman_per_task"].size();
  REQUIRE(tasks >= 4);
  CHECK(figure.width == 3 * 560);  // three panels a row
  CHECK(figure.height > int((tasks + 2) / 3) * 380);  // and a title above them
  CHECK(figure.height < int((tasks + 2) / 3 + 1) * 380);
  std::size_t ink = 0;
  for (std::size_t i = 0; i < figure.pixels.size(); i += 3)
    ink += figure.pixels[i] < 200 || figure.pixels[i + 1] < 200 || figure.pixels[i + 2] < 200;
  const double share = double(ink) / double(figure.width * figure.height);
  CHECK(share > 0.02);  // axes, text and curves
  CHECK(share < 0.6);   // on a white ground
  const std::string nowhere = scratch("no-folder").string() + "/phi.png";
  refused(eval + " --curves " + nowhere, 1,
          "--curves " + nowhere + ": no folder '" + scratch("no-folder").string() + "' to write it in");
  fs::remove(png);  // this dataset's validation split is empty: refused before measuring, and nothing written
  refused(eval + " --split validation --curves " + png.string(), 1,
          "--curves " + png.string() + ": the validation split of '" + data.string() + "' has no task videos to draw");
  CHECK_FALSE(fs::exists(png));
}

// The MPE alone (experiment's victor_mpe.safetensors), here the tiny learned reward's: eval-reward reads its stages
// from the dataset's ground-truth states, so the state metrics are null, while the metrics of the MPE itself
// (motion among each stage's candidates, confidence, progress along the range) are those of the learned reward,
// and all of them those of the learned reward read with the true states.
TEST_CASE("eval-reward measures an MPE alone or a learned reward with the dataset's ground-truth states",
          "[toyworld][cli]") {
  namespace tw = victor::toyworld;
  const fs::path alone = scratch("learn-mpe-alone.safetensors");
  tw::LearnedReward::load(tiny_learned().model, *victor::schemas::paper_sim())
      .save_mpe(alone, {{"command", "victor-toyworld experiment --seed 5"}});
  const auto j = evaluated(alone, ""), whole = evaluated(tiny_learned().model, "");
  CHECK(j["states"] == "ground-truth");
  CHECK(whole["states"] == "classifier");
  for (const char* key : {"state_accuracy", "state_accuracy_per_object", "state_hold_margins"}) {
    INFO(key);
    CHECK(j[key].is_null());
    CHECK_FALSE(whole[key].is_null());
  }
  CHECK(j["provenance"]["command"] == "victor-toyworld experiment --seed 5");
  CHECK_FALSE(whole.contains("provenance"));
  for (const char* key : {"motion_accuracy", "motion_accuracy_per_frame", "motion_frames", "arbitrary_rejection",
                          "motion_rejection", "lambda_m", "progress_range", "task_videos", "misordered_videos"}) {
    INFO(key);
    CHECK(j[key] == whole[key]);
  }
  // With the true states every misordered video stays in its first stage: its objects never reach the states
  // the next stage needs in the task's order.
  CHECK(j["misordered_stage_advances"] == 0);
  const auto ranged = evaluated(planted_model("learn-mpe-ranged-source.safetensors", 20, 5), "");
  const fs::path ranged_alone = scratch("learn-mpe-ranged.safetensors");
  tw::LearnedReward::load(scratch("learn-mpe-ranged-source.safetensors"), *victor::schemas::paper_sim())
      .save_mpe(ranged_alone);
  CHECK(evaluated(ranged_alone, "")["progress_reached_in_tasks"] == ranged["progress_reached_in_tasks"]);
  CHECK(evaluated(ranged_alone, "")["provenance"] == nlohmann::json::object());

  // The tiny validation split holds at most one video of each motion: no pair to rank, so no concordance (null,
  // not an error), while each video still has its falls.
  CHECK(j["motion_videos"]["progress_concordance"]["mean"].is_null());
  for (const auto& [motion, value] : j["motion_videos"]["progress_concordance"]["per_motion"].items())
    CHECK(value.is_null());
  CHECK(j["motion_videos"]["progress_falls"]["mean"].is_number());
  // The whole model read with the true states too (--states ground-truth) is the MPE alone, to the last digit;
  // drawing phi (--curves) leaves the report as it is.
  const fs::path truth_png = scratch("learn-curves-truth.png");
  auto truth = evaluated(tiny_learned().model, " --states ground-truth --curves " + truth_png.string());
  CHECK(fs::file_size(truth_png) > 0);
  CHECK(truth["states"] == "ground-truth");
  truth["provenance"] = j["provenance"];
  CHECK(truth == j);

  refused(eval_command() + alone.string() + " --hold-margin 3", 2,
          "--hold-margin: '" + alone.string() + "' is an MPE alone (a victor-mpe checkpoint)");
  refused(eval_command() + alone.string() + " --states classifier", 2,
          "--states classifier: '" + alone.string() + "' is an MPE alone");
  refused(eval_command() + tiny_learned().model.string() + " --states ground-truth --hold-margin 3", 2,
          "--hold-margin: the stages come from ground-truth states");
  refused(eval_command() + tiny_learned().model.string() + " --states oracle", 2,
          "option --states expects classifier or ground-truth, got \"oracle\"");
  // A dataset of another frame size is refused, for either kind of model, naming both sizes.
  const fs::path small = scratch("learn-data-48");
  REQUIRE(run_toyworld("make-dataset --per-motion 2 --per-task 1 --arbitrary 2 --per-misordered 1 --seed 3 "
                       "--size 48 --out " + small.string()) == 0);
  for (const fs::path& model : {alone, tiny_learned().model})
    refused("eval-reward --data " + small.string() + " --model " + model.string(), 1,
            "dataset '" + small.string() + "': frames are 48x48, but the MPE of '" + model.string() +
                "' reads 64x64 frames (make-dataset --size 64 --views 1)");
  const fs::path other = scratch("learn-other-format.safetensors");
  fs::copy_file(alone, other);
  victor::test::set_metadata(other, "format", "victor-liv");
  refused(eval_command() + other.string(), 1,
          "metadata 'format' is \"victor-liv\", expected \"victor-learned-reward\" (train-reward) or \"victor-mpe\"");
}

// Bad models, data and options are refused by name.
TEST_CASE("eval-reward and train-reward refuse bad models and options by name", "[toyworld][cli]") {
  const std::string eval = eval_command(), model = tiny_learned().model.string();
  refused(eval + model + " --split test", 2, "\"test\"");
  refused(eval + model + " --stickiness 1", 2, "--stickiness");  // must lie in [0, 1)
  refused(eval + model + " --lambda-c 1.5", 2, "--lambda-c");    // a confidence lies in [0, 1]
  refused(eval + model + " --hold-margin -1", 2, "--hold-margin");  // out of range
  refused(eval + scratch("no-such-model.safetensors").string(), 1, "no-such-model.safetensors");
  const fs::path truncated = scratch("truncated.safetensors");
  fs::copy_file(model, truncated);
  fs::resize_file(truncated, fs::file_size(model) / 2);
  refused(eval + truncated.string(), 1, "truncated.safetensors");
  refused("train-reward --data " + scratch("no-such-data").string() + " --out " + model, 1, "no-such-data");
}
