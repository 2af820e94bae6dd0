// MPE training (§4.3): seeded runs whose loss falls and whose motion head beats chance on held-out videos,
// bit-for-bit reproducibility, exact resume from a checkpoint, the loss switches, the stage rivals that
// negatives favour, the learning-rate schedule, the progress anchor (elapsed or to go), and a motion context
// telling apart motions that share frames.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "learn_config.hpp"
#include "synthetic_videos.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/motion/checkpoint.hpp"
#include "victor/motion/progress.hpp"
#include "victor/motion/text_table.hpp"
#include "victor/motion/trainer.hpp"

using namespace victor;

namespace {

using Model = MotionProgressModel<PixelEncoder<float>>;

Model make_model(std::uint64_t seed, std::size_t text_dim, int context_lag = 0) {
  nn::Rng rng(seed);
  return Model(PixelEncoder<float>({.input = 16, .hidden = {64}, .dim = 32}, rng), text_dim,
               {.hidden = {32}, .context_lag = context_lag}, rng);
}

MpeTrainConfig small_config(std::uint64_t seed, long steps) {
  return {.steps = steps, .motion_videos = 16, .arbitrary_videos = 4, .adam = {.lr = 3e-3}, .weights = {}, .seed = seed};
}

// Fraction of held-out frames whose nearest motion text (among all four) is their own motion; with a context
// lag, each frame sees the frame that many steps earlier (the video's first while there is none), as in training.
double motion_accuracy(const Model& model, const Matrix& text, std::span<const TrainingVideo> videos) {
  const nn::Mat<float> motions = text.topRows(text.rows() - 1);
  int right = 0, total = 0;
  Model::tape_type tape;
  nn::Mat<float> f, m, p;
  std::vector<ImageView> context;
  for (const auto& v : videos) {
    context_frames(v.frames, model.context_lag(), context);
    model.forward(v.frames, context, f, m, p, tape);
    Matrix s;
    NegativeL2{}.pairwise(m, motions, s);
    for (Eigen::Index r = 0; r < s.rows(); ++r) {
      Eigen::Index best;
      s.row(r).maxCoeff(&best);
      right += best == v.motion;
      ++total;
    }
  }
  return double(right) / total;
}

bool same_parameters(Model& a, Model& b) {
  nn::Parameters<float> pa, pb;
  a.collect(pa);
  b.collect(pb);
  for (std::size_t i = 0; i < pa.size(); ++i)
    if (*pa[i].value != *pb[i].value) return false;
  return true;
}

// Trains `model` with `cfg` on `train` and returns the mean |WellPosedProgress{anchor_range}(S(p_t, l^b)) - t/(n-1)|
// over the frames of `videos`.
double anchored_progress_error(Model model, const Matrix& table, const MpeTrainConfig& cfg,
                               const test::SyntheticVideos& train, std::span<const TrainingVideo> videos) {
  MpeTrainer trainer(model, table, cfg);
  trainer.train(train.motion, train.arbitrary);
  const WellPosedProgress progress{float(cfg.weights.anchor_range)};
  double error = 0;
  int frames = 0;
  Model::tape_type tape;
  nn::Mat<float> f, m, p;
  for (const auto& v : videos) {
    model.forward(v.frames, f, m, p, tape);
    for (Eigen::Index t = 0; t < p.rows(); ++t, ++frames)
      error += std::abs(progress(NegativeL2{}(p.row(t), table.row(v.motion))) - double(t) / double(p.rows() - 1));
  }
  return error / frames;
}

}  // namespace

TEST_CASE("a short seeded MPE run lowers the loss and recognises motions far above chance", "[learn][mpe]") {
  const test::SyntheticVideos train(1, 24, 16), held_out(2, 6, 0);
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*schema, text);
  const long steps = test::scaled_steps(240);
  double accuracy = 0;
  for (std::uint64_t attempt = 0; attempt < 3 && accuracy < 0.8; ++attempt) {  // bounded retries
    Model model = make_model(10 + attempt, text.dim());
    MpeTrainer trainer(model, table, small_config(attempt, steps));
    double first = 0, last = 0;
    for (long s = 0; s < steps; ++s) {
      const double l = trainer.step(train.motion, train.arbitrary).total;
      if (s < 20) first += l / 20;
      if (s >= steps - 20) last += l / 20;
    }
    CHECK(last < 0.7 * first);
    accuracy = motion_accuracy(model, table, held_out.motion);
  }
  CHECK(accuracy >= 0.8);  // chance is 0.25
}

TEST_CASE("a motion context tells apart motions that run over the same frames in opposite directions", "[learn][mpe]") {
  // Right and left share a band: one frame cannot tell them apart, a frame and its context two steps back can.
  const test::SyntheticVideos train(1, 24, 16, true), held_out(2, 6, 0, true);
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*test::synthetic_schema(), text);
  const long steps = test::scaled_steps(300);
  auto trained_accuracy = [&](std::uint64_t seed, int lag) {
    Model model = make_model(10 + seed, text.dim(), lag);
    MpeTrainer trainer(model, table, small_config(seed, steps));
    trainer.train(train.motion, train.arbitrary);
    return motion_accuracy(model, table, held_out.motion);
  };
  double with_context = 0;
  for (std::uint64_t attempt = 0; attempt < 3 && with_context < 0.9; ++attempt) with_context = trained_accuracy(attempt, 2);  // bounded retries
  CHECK(with_context >= 0.9);
  CHECK(trained_accuracy(0, 0) < 0.85);  // single frames: right and left near chance between them, about 0.75 overall
}

TEST_CASE("MPE training is reproducible bit for bit and resumes exactly from a checkpoint", "[learn][mpe]") {
  const test::SyntheticVideos train(3, 4, 4);
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*schema, text);

  Model a = make_model(1, text.dim()), b = make_model(1, text.dim());
  MpeTrainer ta(a, table, small_config(5, 12)), tb(b, table, small_config(5, 12));
  ta.train(train.motion, train.arbitrary);
  tb.train(train.motion, train.arbitrary);
  CHECK(same_parameters(a, b));

  // Six steps, save, reload into a fresh model and trainer, six more: the same as twelve straight.
  Model c = make_model(1, text.dim());
  MpeTrainer tc(c, table, small_config(5, 6));
  tc.train(train.motion, train.arbitrary);
  safetensors::Writer w;
  write_mpe(w, c, "mpe.");
  tc.save_state(w, "mpe.");
  const auto file = safetensors::from_bytes(w.to_bytes(), "resume");
  Model d = read_mpe<PixelEncoder<float>>(file, "mpe.");
  MpeTrainer td(d, table, small_config(5, 12));
  td.load_state(file, "mpe.");
  CHECK(td.step_count() == 6);
  td.train(train.motion, train.arbitrary);
  CHECK(td.step_count() == 12);
  CHECK(same_parameters(a, d));

  Model e = make_model(2, text.dim());
  CHECK_FALSE(same_parameters(a, e));
}

TEST_CASE("dropping a loss term zeroes it and its gradient", "[learn][mpe]") {
  const test::SyntheticVideos train(4, 2, 2);
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*schema, text);
  Model model = make_model(3, text.dim());
  auto cfg = small_config(0, 1);
  cfg.weights = {.tcn = 0, .mcn = 1, .lfcn = 0};
  MpeTrainer trainer(model, table, cfg);
  const auto l = trainer.step(train.motion, train.arbitrary);
  CHECK(l.tcn == 0);
  CHECK(l.lfcn == 0);
  CHECK(l.anchor == 0);  // off unless weighted: the paper's L_total
  CHECK(l.pcn == 0);
  CHECK(l.mcn > 0);
  CHECK(l.total == l.mcn);
}

TEST_CASE("the progress anchor makes well-posed progress read the fraction of the motion done", "[learn][mpe]") {
  const test::SyntheticVideos train(1, 24, 16), held_out(2, 6, 0);
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*test::synthetic_schema(), text);
  const long steps = test::scaled_steps(300);
  auto progress_error = [&](std::uint64_t seed, double anchor) {
    auto cfg = small_config(seed, steps);
    cfg.weights.anchor = anchor;
    cfg.weights.anchor_range = 4;
    return anchored_progress_error(make_model(10 + seed, text.dim()), table, cfg, train, held_out.motion);
  };
  double anchored = 1;
  for (std::uint64_t attempt = 0; attempt < 3 && anchored > 0.12; ++attempt) anchored = progress_error(attempt, 2);  // bounded retries
  CHECK(anchored <= 0.12);
  CHECK(progress_error(0, 0) > 2 * anchored);  // the paper's L_total orders frames but leaves their distances free
}

TEST_CASE("the to-go anchor reads the same progress at the same place, however late a video starts", "[learn][mpe]") {
  // Training videos start anywhere along their motion's path (the last 3 to 10 of its 10 frames); held-out
  // videos run the whole path, so frame t is 9 - t steps from the goal. Elapsed-fraction labels call every
  // video's first frame 0 wherever it starts; to-go labels call frame t of any video 1 - (steps to go)/9.
  test::SyntheticVideos late(1, 24, 16);
  const test::SyntheticVideos held_out(2, 6, 0);
  nn::Rng cut(5);
  for (auto& v : late.motion) {
    const auto skipped = std::ptrdiff_t(cut.index(8));
    v.frames.erase(v.frames.begin(), v.frames.begin() + skipped);
    v.states.erase(v.states.begin(), v.states.begin() + skipped);
    v.boxes.erase(v.boxes.begin(), v.boxes.begin() + skipped);
  }
  // Every motion keeps one whole-path video, so H_b = 9 for all.
  late.motion.insert(late.motion.end(), held_out.motion.begin(), held_out.motion.begin() + 4);
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*test::synthetic_schema(), text);
  const long steps = test::scaled_steps(300);
  const std::span<const TrainingVideo> unseen = std::span<const TrainingVideo>(held_out.motion).subspan(4);
  auto progress_error = [&](std::uint64_t seed, bool to_go) {
    auto cfg = small_config(seed, steps);
    cfg.weights.anchor = 2;
    cfg.weights.anchor_range = 4;
    cfg.anchor_to_go = to_go;
    return anchored_progress_error(make_model(10 + seed, text.dim()), table, cfg, late, unseen);
  };
  double to_go = 1;
  for (std::uint64_t attempt = 0; attempt < 3 && to_go > 0.15; ++attempt) to_go = progress_error(attempt, true);  // bounded retries
  CHECK(to_go <= 0.15);
  CHECK(progress_error(0, false) > 1.5 * to_go);
}

TEST_CASE("the trainer rejects bad inputs with clear errors", "[learn][mpe]") {
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*schema, text);
  Model model = make_model(3, text.dim());
  CHECK_THROWS_WITH(MpeTrainer(model, Matrix(5, 8), small_config(0, 1)), Catch::Contains("width 8"));
  // Each setting out of range is refused by name, with what was expected.
  const auto refused = [&](auto change, const std::string& message) {
    MpeTrainConfig c = small_config(0, 1);
    change(c);
    CHECK_THROWS_WITH(MpeTrainer(model, table, c), Catch::Contains(message));
  };
  refused([](MpeTrainConfig& c) { c.steps = -1; }, "steps is -1");
  refused([](MpeTrainConfig& c) { c.motion_videos = 0; }, "motion_videos (B) is 0");
  refused([](MpeTrainConfig& c) { c.arbitrary_videos = -2; }, "arbitrary_videos (N) is -2");
  refused([](MpeTrainConfig& c) { c.rival_negatives = 1.5; }, "rival_negatives is 1.5");
  refused([](MpeTrainConfig& c) { c.neighbour_negatives = -0.1; }, "neighbour_negatives is -0.1");
  refused([](MpeTrainConfig& c) { c.neighbour_negatives = std::nan(""); },
          "neighbour_negatives is nan, expected a value in [0, 1]");
  refused([](MpeTrainConfig& c) { c.final_lr = 2; }, "final_lr is 2");
  for (double p : {0.0, 1.0}) {  // the ends of the range are taken
    MpeTrainConfig c = small_config(0, 1);
    c.rival_negatives = c.neighbour_negatives = c.final_lr = p;
    CHECK_NOTHROW(MpeTrainer(model, table, c));
  }
  MpeTrainer trainer(model, table, small_config(0, 1));
  std::vector<TrainingVideo> none;
  CHECK_THROWS_WITH(trainer.step(none, none), Catch::Contains("no motion videos"));
  test::SyntheticVideos train(4, 1, 0);
  train.motion[0].frames.resize(2);
  std::vector<TrainingVideo> shortv{train.motion[0]};
  CHECK_THROWS_WITH(trainer.step(shortv, none), Catch::Contains("at least 3 frames"));
  train.motion[1].motion = 9;
  std::vector<TrainingVideo> badlabel{train.motion[1]};
  CHECK_THROWS_WITH(trainer.step(badlabel, none), Catch::Contains("motion 9"));
}

TEST_CASE("stage_rivals: every other candidate of every stage a motion appears in", "[learn][mpe]") {
  Schema s = *test::synthetic_schema();
  s.stages = {{"a", 0, {}, {}, {0, 1}}, {"b", 0, {}, {}, {1, 2}}, {"c", 0, {}, {}, {2, 1}}};
  const auto r = stage_rivals(s);
  REQUIRE(r.size() == 4);
  CHECK(r[0] == std::vector<MotionId>{1});
  CHECK(r[1] == std::vector<MotionId>{0, 2});  // motion 2 shares two stages with it, listed once
  CHECK(r[2] == std::vector<MotionId>{1});
  CHECK(r[3].empty());  // in no stage: its negatives stay uniform

  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(s, text);
  Model model = make_model(3, text.dim());
  CHECK_THROWS_WITH(MpeTrainer(model, table, small_config(0, 1), {{1}, {0}}), Catch::Contains("rivals of 2 motions"));
  CHECK_THROWS_WITH(MpeTrainer(model, table, small_config(0, 1), {{1}, {0}, {2}, {}}), Catch::Contains("rival 2"));
  // Rival negatives change the sampled batch, and so the step's losses.
  const test::SyntheticVideos train(4, 4, 2);
  auto cfg = small_config(7, 1);
  cfg.rival_negatives = 1;
  Model a = make_model(3, text.dim()), b = make_model(3, text.dim());
  MpeTrainer uniform(a, table, cfg), rivals(b, table, cfg, {{3}, {3}, {3}, {0}});
  CHECK(uniform.step(train.motion, train.arbitrary).mcn != rivals.step(train.motion, train.arbitrary).mcn);
}

TEST_CASE("stage_neighbours: the motions just before and after one in a stage's order", "[learn][mpe]") {
  Schema s = *test::synthetic_schema();
  s.stages = {{"a", 0, {}, {}, {0, 1, 2}}, {"b", 0, {}, {}, {2, 1}}};
  const auto n = stage_neighbours(s);
  REQUIRE(n.size() == 4);
  CHECK(n[0] == std::vector<MotionId>{1});     // not 2: a rival of 0 (stage_rivals), but not next to it
  CHECK(n[1] == std::vector<MotionId>{0, 2});  // 2 after it in "a" and before it in "b", listed once
  CHECK(n[2] == std::vector<MotionId>{1});
  CHECK(n[3].empty());
  CHECK(stage_rivals(s)[0] == std::vector<MotionId>{1, 2});

  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(s, text);
  Model model = make_model(3, text.dim());
  CHECK_THROWS_WITH(MpeTrainer(model, table, small_config(0, 1), {}, {{1}, {0}}),
                    Catch::Contains("neighbours of 2 motions for 4 motions"));
  CHECK_THROWS_WITH(MpeTrainer(model, table, small_config(0, 1), {}, {{1}, {0}, {2}, {}}),
                    Catch::Contains("motion 2 has neighbour 2"));
  // With probability 1 every motion video's negative is its neighbour: the same draws as rivals of one motion
  // each at rival_negatives 1 (the neighbour draw takes the same two numbers), unlike the default draw.
  const test::SyntheticVideos train(4, 4, 2);
  const std::vector<std::vector<MotionId>> one{{3}, {3}, {3}, {0}};
  auto rival = small_config(7, 1), neighbour = rival, paper = rival;
  rival.rival_negatives = 1;
  neighbour.rival_negatives = 0, neighbour.neighbour_negatives = 1;
  paper.rival_negatives = 0;
  Model a = make_model(3, text.dim()), b = make_model(3, text.dim()), c = make_model(3, text.dim()),
        d = make_model(3, text.dim());
  const auto by_rival = MpeTrainer(a, table, rival, one).step(train.motion, train.arbitrary);
  const auto by_neighbour = MpeTrainer(b, table, neighbour, {}, one).step(train.motion, train.arbitrary);
  CHECK(by_neighbour.mcn == by_rival.mcn);
  CHECK(by_neighbour.total == by_rival.total);
  // At 0 the neighbours draw nothing: the paper's batch, bit for bit.
  paper.neighbour_negatives = 0;
  const auto unused = MpeTrainer(c, table, paper, {}, one).step(train.motion, train.arbitrary);
  const auto none = MpeTrainer(d, table, paper).step(train.motion, train.arbitrary);
  CHECK(unused.total == none.total);
  CHECK(by_neighbour.mcn != none.mcn);
}

TEST_CASE("the progress contrast adds L_pcn to the paper's batch and changes nothing else", "[learn][mpe]") {
  const test::SyntheticVideos train(4, 4, 2);
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*test::synthetic_schema(), text);
  auto paper = small_config(3, 1), contrast = paper;
  contrast.weights.progress_contrast = 0.5;
  Model a = make_model(3, text.dim()), b = make_model(3, text.dim());
  const auto l0 = MpeTrainer(a, table, paper).step(train.motion, train.arbitrary);
  const auto l1 = MpeTrainer(b, table, contrast).step(train.motion, train.arbitrary);
  CHECK(l0.pcn == 0);
  CHECK(l1.pcn > 0);
  // The same triplets and negatives: L_pcn draws nothing of its own.
  CHECK(l1.tcn == l0.tcn);
  CHECK(l1.mcn == l0.mcn);
  CHECK(l1.lfcn == l0.lfcn);
  CHECK(l1.total == Approx(l0.total + 0.5 * l1.pcn));
}

// TrainingVideo::mimics: a decoy's L_mcn negative is the motion it mimics; nothing else of the batch changes.
TEST_CASE("an arbitrary video that mimics a motion takes that motion's text as its negative", "[learn][mpe]") {
  const test::SyntheticVideos train(4, 4, 2);
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*test::synthetic_schema(), text);
  const auto cfg = small_config(3, 1);
  auto step = [&](const std::vector<TrainingVideo>& arbitrary) {
    Model model = make_model(3, text.dim());
    return MpeTrainer(model, table, cfg).step(train.motion, arbitrary);
  };
  const auto paper = step(train.arbitrary);
  std::vector<float> mcn;
  for (MotionId m = 0; m < 4; ++m) {
    std::vector<TrainingVideo> decoys = train.arbitrary;
    for (auto& v : decoys) v.mimics = m;
    const auto l = step(decoys);
    CHECK(l.tcn == paper.tcn);  // the same triplets: only l^{≠b} of the arbitrary videos moves
    CHECK(l.lfcn == paper.lfcn);
    mcn.push_back(l.mcn);
  }
  // Every negative is motion m, so each m gives its own L_mcn, and at least one differs from the random draw.
  CHECK(std::set<float>(mcn.begin(), mcn.end()).size() == 4);
  CHECK(std::any_of(mcn.begin(), mcn.end(), [&](float x) { return x != paper.mcn; }));
  std::vector<TrainingVideo> bad = train.arbitrary;
  for (auto& v : bad) v.mimics = 9;
  CHECK_THROWS_WITH(step(bad), Catch::Contains("mimics motion 9"));
}

TEST_CASE("the cosine schedule decays the learning rate to final_lr at the last step", "[learn][mpe]") {
  const test::SyntheticVideos train(4, 2, 2);
  const auto schema = test::synthetic_schema();
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*schema, text);
  auto cfg = small_config(2, 4);
  cfg.final_lr = 0;
  Model a = make_model(4, text.dim()), b = make_model(4, text.dim()), c = make_model(4, text.dim());
  MpeTrainer ta(a, table, cfg);
  ta.train(train.motion, train.arbitrary);
  MpeTrainer tb(b, table, cfg);
  tb.train(train.motion, train.arbitrary);
  ta.step(train.motion, train.arbitrary);  // past the schedule's end the rate is adam.lr * final_lr = 0
  CHECK(same_parameters(a, b));
  cfg.final_lr = 1;  // a constant rate: the first steps differ from the decayed run only after step 0
  MpeTrainer tc(c, table, cfg);
  tc.train(train.motion, train.arbitrary);
  CHECK_FALSE(same_parameters(b, c));
}
