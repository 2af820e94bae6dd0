// Choosing among MPEs by cross-video progress concordance or progress falls (victor/motion/validation.hpp): the
// pair count and the deepest fall on hand-made readings, the scoring of each motion's frames against its own text
// row with the trainer's context frames (through a scripted model), its errors, and a trained MPE's concordance
// far above an untrained one's. And
// choosing lambda_m from a model's progress range (victor/motion/lambda_m.hpp) on the same scripted model.
#include <catch2/catch.hpp>

#include <cmath>
#include <deque>

#include "learn_config.hpp"
#include "synthetic_videos.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/motion/lambda_m.hpp"
#include "victor/motion/progress.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/motion/text_table.hpp"
#include "victor/motion/trainer.hpp"
#include "victor/motion/validation.hpp"

using namespace victor;

namespace {

// p of a frame is its one pixel's value; it checks that every frame's context is the frame `lag` earlier in
// its video (the first while there is none), as MpeTrainer forms it.
struct ScriptedModel {
  using scalar_type = float;
  struct tape_type {};
  std::size_t lag = 0;
  std::size_t* forwards = nullptr;  // counts the calls of forward where set
  std::size_t context_lag() const { return lag; }
  void forward(std::span<const ImageView> frames, std::span<const ImageView> context, nn::Mat<float>&, nn::Mat<float>&,
               nn::Mat<float>& p, tape_type&) const {
    if (forwards) ++*forwards;
    REQUIRE(context.size() == (lag ? frames.size() : 0));
    p.resize(Eigen::Index(frames.size()), 1);
    for (std::size_t t = 0; t < frames.size(); ++t) {
      if (lag) REQUIRE(context[t].data == frames[t >= lag ? t - lag : 0].data);
      p(Eigen::Index(t), 0) = frames[t].data[0];
    }
  }
};

struct ScriptedVideos {
  std::deque<Image> images;
  std::vector<TrainingVideo> videos;
  void add(MotionId motion, std::initializer_list<int> values) {
    TrainingVideo v;
    v.motion = motion;
    for (int x : values) {
      images.emplace_back(1, 1, 1);
      images.back().pixels[0] = std::uint8_t(x);
      v.frames.push_back(images.back().view());
    }
    videos.push_back(std::move(v));
  }
};

// The definition, pair by pair in O(n^2): the reference the O(n log n) count must match exactly.
double concordance_by_pairs(std::span<const ProgressReading> r) {
  double agree = 0, pairs = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    for (std::size_t j = i + 1; j < r.size(); ++j) {
      if (r[i].video == r[j].video || r[i].to_go == r[j].to_go) continue;
      pairs += 1;
      const double gain = r[i].to_go < r[j].to_go ? r[i].score - r[j].score : r[j].score - r[i].score;
      agree += gain > 0 ? 1.0 : gain == 0 ? 0.5 : 0.0;
    }
  return pairs > 0 ? agree / pairs : -1.0;
}

}  // namespace

TEST_CASE("cross_video_concordance: pairs of different videos, ranked by steps to go", "[learn][validation]") {
  using R = ProgressReading;
  // Ordered as steps to go across videos: every pair agrees.
  const std::vector<R> rising{{2, -2, 0}, {1, -1, 0}, {0, 0, 0}, {2, -2, 1}, {1, -1, 1}, {0, 0, 1}};
  CHECK(cross_video_concordance(rising) == 1.0);
  // Reversed: every pair disagrees.
  const std::vector<R> falling{{2, 2, 0}, {1, 1, 0}, {0, 0, 0}, {2, 2, 1}, {1, 1, 1}, {0, 0, 1}};
  CHECK(cross_video_concordance(falling) == 0.0);
  // Video 0 falls within itself, but both pairs across the videos agree: pairs within one video do not count.
  const std::vector<R> within{{1, 5, 0}, {0, 0, 0}, {1, -10, 1}, {0, 10, 1}};
  CHECK(cross_video_concordance(within) == 1.0);
  // Equal scores count half; equal steps to go do not count.
  const std::vector<R> ties{{1, 3, 0}, {0, 3, 1}, {1, 7, 2}};
  CHECK(cross_video_concordance(ties) == Approx((0.5 + 0.0) / 2));
  // Three videos, one pair out of order.
  const std::vector<R> mixed{{0, 1, 0}, {1, 2, 1}, {2, 0, 2}};
  CHECK(cross_video_concordance(mixed) == Approx(2.0 / 3));
  // No pair from two videos: undefined.
  const std::vector<R> one_video{{1, 0, 0}, {0, 1, 0}};
  CHECK(cross_video_concordance(one_video) == -1.0);
}

TEST_CASE("cross_video_concordance counts exactly as pair by pair, on sets of any size", "[learn][validation]") {
  nn::Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    // Few distinct steps to go and scores, videos out of order: ties of both kinds and interleaved videos.
    const std::size_t n = rng.index(40), videos = 1 + rng.index(5), to_go = 1 + rng.index(6), scores = 1 + rng.index(8);
    std::vector<ProgressReading> r;
    for (std::size_t i = 0; i < n; ++i)
      r.push_back({rng.index(to_go), double(rng.index(scores)) - 3.5, rng.index(videos)});
    INFO("trial " << trial << ", " << n << " readings");
    REQUIRE(cross_video_concordance(r) == concordance_by_pairs(r));
  }
  // 2000 videos of 100 frames: 2 x 10^10 pairs, out of reach pair by pair. Progress that rises towards the end
  // agrees on every pair. Scored backwards, video 0's pairs with each other video agree as they do with video 1
  // alone, which the reference counts; the other videos' pairs still all agree.
  std::vector<ProgressReading> large;
  for (std::size_t v = 0; v < 2000; ++v)
    for (std::size_t t = 0; t < 100; ++t) large.push_back({99 - t, double(t), v});
  CHECK(cross_video_concordance(large) == 1.0);
  for (std::size_t t = 0; t < 100; ++t) large[t].score = double(99 - t);
  const double per_video_pair = 100.0 * 99, pairs = 2000.0 * 1999 / 2 * per_video_pair;
  const double with_0 = concordance_by_pairs(std::span(large).first(200)) * per_video_pair;
  REQUIRE(with_0 < per_video_pair);
  CHECK(cross_video_concordance(large) ==
        Approx((pairs - 1999 * per_video_pair + 1999 * with_0) / pairs).epsilon(1e-12));

  std::vector<ProgressReading> broken{{1, 0.5, 0}, {0, std::nan(""), 3}};
  CHECK_THROWS_WITH(cross_video_concordance(broken), Catch::Contains("reading 1 (video 3, 0 steps to go) scores NaN"));
}

TEST_CASE("progress_scores' concordance scores each motion's frames against its own text row", "[learn][validation]") {
  // Text rows: motion 0 at 100, motion 1 at 0, motion 2 at 50, l^n at 200.
  Matrix text(4, 1);
  text << 100, 0, 50, 200;
  ScriptedVideos s;
  s.add(0, {10, 40, 90});  // motion 0 rises towards its row: every cross-video pair agrees
  s.add(0, {30, 60, 95});
  s.add(1, {10, 40, 90});  // motion 1 moves away from its row: every pair disagrees
  s.add(1, {20, 50, 80});
  s.add(2, {0, 50});       // a single video of motion 2: no value
  s.add(arbitrary_motion, {200, 0, 200});  // skipped
  for (std::size_t lag : {0, 2}) {
    INFO("context lag " << lag);
    std::size_t forwards = 0;
    const ProgressConcordance c = progress_scores(ScriptedModel{lag, &forwards}, text, s.videos).concordance;
    CHECK(forwards == 5);  // one pass over the motion videos serves both scores; the arbitrary one is skipped
    REQUIRE(c.per_motion.size() == 3);
    CHECK(c.per_motion[0] == 1.0);
    CHECK(c.per_motion[1] == 0.0);
    CHECK(c.per_motion[2] == -1.0);
    CHECK(c.mean == 0.5);
  }

  s.add(7, {1, 2, 3});
  CHECK_THROWS_WITH(progress_scores(ScriptedModel{}, text, s.videos),
                    Catch::Contains("progress_scores: video 6 has motion 7") && Catch::Contains("0..2"));
  CHECK_THROWS_WITH(progress_scores(ScriptedModel{}, Matrix(1, 1), s.videos), Catch::Contains("got 1 rows"));
  ScriptedVideos single;  // no motion has two videos to compare: no concordance, yet falls
  single.add(0, {1, 2, 3});
  single.add(1, {1, 2, 3});
  const ProgressScores one = progress_scores(ScriptedModel{}, text, single.videos);
  CHECK(one.concordance.mean == -1.0);
  CHECK(one.concordance.per_motion == std::vector<double>{-1, -1, -1});
  CHECK(one.falls.mean == Approx(0.5));  // motion 0 rises to its row, motion 1 falls throughout
}

TEST_CASE("deepest_fall: the largest drop below the best before it as a share of the range", "[learn][validation]") {
  CHECK(deepest_fall(std::vector<double>{}) == 0.0);
  CHECK(deepest_fall(std::vector<double>{3, 3, 3}) == 0.0);      // flat: no range
  CHECK(deepest_fall(std::vector<double>{-9, -5, -2, 0}) == 0.0);  // rising
  CHECK(deepest_fall(std::vector<double>{0, 10, 2, 8, 12}) == Approx(8.0 / 12));  // 10 then 2, range 0..12
  CHECK(deepest_fall(std::vector<double>{0, 10, 6, 12, 3}) == Approx(9.0 / 12));  // the later, deeper drop
  CHECK(deepest_fall(std::vector<double>{5, 1}) == 1.0);  // falling throughout: the best, then the worst
  // A share of the range: invariant to the affine reading of WellPosedProgress.
  const std::vector<double> d{-30, -12, -20, -4};
  std::vector<double> progress;
  for (double x : d) progress.push_back(WellPosedProgress{36}(float(x)));
  CHECK(deepest_fall(progress) == Approx(deepest_fall(d)).epsilon(1e-6));
  CHECK_THROWS_WITH(deepest_fall(std::vector<double>{1, std::nan("")}), Catch::Contains("NaN"));
}

TEST_CASE("progress_scores' falls score each motion's videos against its own text row", "[learn][validation]") {
  // Text rows: motion 0 at 100, motion 1 at 0, motion 2 at 50, l^n at 200; S is -|p - row|.
  Matrix text(4, 1);
  text << 100, 0, 50, 200;
  ScriptedVideos s;
  s.add(0, {10, 40, 90});      // rises to its row: no fall
  s.add(0, {10, 90, 50, 100});  // S -90, -10, -50, 0: a fall of 40 over a range of 90
  s.add(1, {10, 40, 90});      // moves away from its row throughout: a fall of the whole range
  s.add(arbitrary_motion, {200, 0, 200});  // skipped
  for (std::size_t lag : {0, 2}) {
    INFO("context lag " << lag);
    const ProgressFalls f = progress_scores(ScriptedModel{lag}, text, s.videos).falls;
    REQUIRE(f.per_motion.size() == 3);
    CHECK(f.per_motion[0] == Approx(40.0 / 90 / 2));
    CHECK(f.per_motion[1] == 1.0);
    CHECK(f.per_motion[2] == -1.0);  // no video
    CHECK(f.mean == Approx((40.0 / 90 / 2 + 1) / 2));
  }
  s.add(7, {1, 2, 3});
  CHECK_THROWS_WITH(progress_scores(ScriptedModel{}, text, s.videos),
                    Catch::Contains("video 4 has motion 7") && Catch::Contains("0..2"));
  ScriptedVideos arbitrary_only;  // no motion video: neither score has a value
  arbitrary_only.add(arbitrary_motion, {1, 2});
  const ProgressScores none = progress_scores(ScriptedModel{}, text, arbitrary_only.videos);
  CHECK(none.falls.mean == -1.0);
  CHECK(none.falls.per_motion == std::vector<double>{-1, -1, -1});
  CHECK(none.concordance.mean == -1.0);
}

TEST_CASE("a trained MPE's progress on held-out videos ranks better and falls less than an untrained one's",
          "[learn][validation]") {
  using Model = MotionProgressModel<PixelEncoder<float>>;
  const test::SyntheticVideos train(1, 24, 16), held_out(2, 6, 0);
  const HashTextEncoder text{.width = 16};
  const Matrix table = motion_text_table(*test::synthetic_schema(), text);
  auto model = [&](std::uint64_t seed) {
    nn::Rng rng(seed);
    return Model(PixelEncoder<float>({.input = 16, .hidden = {64}, .dim = 32}, rng), text.dim(), {.hidden = {32}}, rng);
  };
  const ProgressScores untrained = progress_scores(model(10), table, held_out.motion);
  double trained = 0, trained_falls = 1;
  for (std::uint64_t attempt = 0; attempt < 3 && (trained < 0.8 || trained_falls > 0.5 * untrained.falls.mean);
       ++attempt) {  // bounded retries
    Model m = model(10 + attempt);
    MpeTrainer trainer(m, table, {.steps = test::scaled_steps(240), .motion_videos = 16, .arbitrary_videos = 4,
                                  .adam = {.lr = 3e-3}, .weights = {}, .seed = attempt});
    trainer.train(train.motion, train.arbitrary);
    const ProgressScores scores = progress_scores(m, table, held_out.motion);
    trained = scores.concordance.mean, trained_falls = scores.falls.mean;
  }
  CHECK(trained >= 0.8);
  CHECK(untrained.concordance.mean < 0.7);
  INFO("progress falls: trained " << trained_falls << ", untrained " << untrained.falls.mean);
  CHECK(trained_falls <= 0.5 * untrained.falls.mean);
}

TEST_CASE("choose_lambda_m: the largest mean distance to the motion's text at its videos' first frames", "[learn][validation]") {
  // Text rows: motion 0 at 100, motion 1 at 0, motion 2 at 50, l^n at 200; p of a frame is its pixel.
  Matrix text(4, 1);
  text << 100, 0, 50, 200;
  ScriptedVideos s;
  s.add(0, {10, 40, 90});  // first frames 90 and 60 from row 0: mean 75, the largest
  s.add(0, {40, 60, 95});
  s.add(1, {10, 5});       // 10 from row 1
  s.add(2, {0, 50});       // 50 from row 2
  s.add(arbitrary_motion, {255, 0});  // skipped: 55 from l^n, 155 from row 0
  CHECK(choose_lambda_m(ScriptedModel{}, text, s.videos) == 75.0f);
  // WellPosedProgress then reads 0 at the longest-range motion's mean start, and above 0 at the others'.
  const WellPosedProgress progress{choose_lambda_m(ScriptedModel{}, text, s.videos)};
  CHECK(progress(-75) == 0.0f);
  CHECK(progress(-10) > 0.8f);
  CHECK(progress(-50) > 0.3f);

  // A model with a motion context sees each first frame as its own context.
  struct ContextModel : ScriptedModel {
    void forward(std::span<const ImageView> frames, std::span<const ImageView> context, nn::Mat<float>& f,
                 nn::Mat<float>& m, nn::Mat<float>& p, tape_type& tape) const {
      REQUIRE(context.size() == frames.size());
      if (frames.front().data[0] == 10)  // the first frames' call (the last frames' begins with 90)
        for (std::size_t t = 0; t < frames.size(); ++t) REQUIRE(context[t].data == frames[t].data);
      ScriptedModel{}.forward(frames, {}, f, m, p, tape);
    }
  };
  CHECK(choose_lambda_m(ContextModel{{2}}, text, s.videos) == 75.0f);

  ScriptedVideos at_goal;  // every video starts on its text row: no range to scale by
  at_goal.add(0, {100, 100});
  at_goal.add(1, {0, 3});
  CHECK_THROWS_WITH(choose_lambda_m(ScriptedModel{}, text, at_goal.videos),
                    Catch::Contains("progress range on 2 first frames is 0") && Catch::Contains("> 0"));
  ScriptedVideos none;
  none.add(arbitrary_motion, {1, 2});
  CHECK_THROWS_WITH(choose_lambda_m(ScriptedModel{}, text, none.videos), Catch::Contains("no motion video"));
  s.add(3, {1, 2});  // row 3 is l^n, not a motion
  CHECK_THROWS_WITH(choose_lambda_m(ScriptedModel{}, text, s.videos),
                    Catch::Contains("video 5 has motion 3") && Catch::Contains("0..2"));
  CHECK_THROWS_WITH(choose_lambda_m(ScriptedModel{}, Matrix(1, 1), s.videos), Catch::Contains("got 1 rows"));
}

TEST_CASE("measure_progress_range: each motion's mean distance at its videos' first and last frames", "[learn][validation]") {
  Matrix text(4, 1);
  text << 100, 0, 50, 200;
  ScriptedVideos s;
  s.add(0, {10, 40, 90});  // from row 0: starts 90 and 60, ends 10 and 5
  s.add(0, {40, 60, 95});
  s.add(1, {10, 5});       // from row 1: starts 10, ends 5
  s.add(arbitrary_motion, {255, 0});
  const ProgressRange r = measure_progress_range(ScriptedModel{}, text, s.videos);
  CHECK(r.start[0] == 75.0);
  CHECK(r.end[0] == 7.5);
  CHECK(r.start[1] == 10.0);
  CHECK(r.end[1] == 5.0);
  CHECK(r.videos == std::vector<int>{2, 1, 0});
  CHECK(std::isnan(r.start[2]));  // motion 2 has no video
  CHECK(choose_lambda_m(r) == 75.0f);

  // The last frame's context is the trainer's, the frame `lag` steps back in its video.
  struct LastContext : ScriptedModel {
    void forward(std::span<const ImageView> frames, std::span<const ImageView> context, nn::Mat<float>& f,
                 nn::Mat<float>& m, nn::Mat<float>& p, tape_type& tape) const {
      REQUIRE(context.size() == 3);
      if (frames[0].data[0] == 90) {  // last frames 90, 95, 5 with contexts 10, 40, 10 (a two-frame video's first)
        CHECK(context[0].data[0] == 10);
        CHECK(context[1].data[0] == 40);
        CHECK(context[2].data[0] == 10);
      }
      ScriptedModel{}.forward(frames, {}, f, m, p, tape);
    }
  };
  CHECK(measure_progress_range(LastContext{{2}}, text, s.videos).end[0] == 7.5);

  ScriptedVideos empty = s;
  empty.videos.push_back({});
  empty.videos.back().motion = 1;
  CHECK_THROWS_WITH(measure_progress_range(ScriptedModel{}, text, empty.videos),
                    Catch::Contains("video 4 has no frames"));
}

TEST_CASE("CalibratedProgress reads each motion from 0 at its mean start to at_end at its mean end", "[learn][validation]") {
  const ProgressRange r{{24, 18}, {14, 13}, {30, 30}};
  const CalibratedProgress progress(r);
  CHECK(progress.motions() == 2);
  CHECK(progress(-24, 0) == 0.0f);
  CHECK(progress(-19, 0) == Approx(0.5f));
  CHECK(progress(-14, 0) == 1.0f);
  CHECK(progress(-30, 0) == 0.0f);  // clamped on both sides
  CHECK(progress(-2, 0) == 1.0f);
  CHECK(progress(-15.5f, 1) == Approx(0.5f));  // motion 1 spans 18 to 13
  // Reading at_end at the mean end, progress keeps rising nearer than it, to 1 at distance 0.
  const CalibratedProgress short_of_end(r, 0.8f);
  CHECK(short_of_end.at_end() == 0.8f);
  CHECK(short_of_end(-24, 0) == 0.0f);
  CHECK(short_of_end(-19, 0) == Approx(0.4f));
  CHECK(short_of_end(-14, 0) == Approx(0.8f));
  CHECK(short_of_end(-7, 0) == Approx(0.9f));
  CHECK(short_of_end(0, 0) == 1.0f);
  CHECK(short_of_end(-30, 0) == 0.0f);
  for (float bad : {0.0f, 1.5f, std::nanf("")})
    CHECK_THROWS_WITH(CalibratedProgress(r, bad), Catch::Contains("at_end is") && Catch::Contains("(0, 1]"));
  CHECK_THROWS_WITH(progress(-1, 2), Catch::Contains("motion 2 is outside the 2 calibrated motions"));
  CHECK_THROWS_WITH(progress(-1, -1), Catch::Contains("motion -1"));

  CHECK_THROWS_WITH(CalibratedProgress(ProgressRange{{24, 18}, {14, 13}, {30, 0}}),
                    Catch::Contains("motion 1 has no video"));
  CHECK_THROWS_WITH(CalibratedProgress(ProgressRange{{24, 12}, {14, 13}, {30, 30}}),
                    Catch::Contains("motion 1 starts at distance 12") && Catch::Contains("start above the end"));
  CHECK_THROWS_WITH(CalibratedProgress(ProgressRange{{24, 18}, {14, -1}, {30, 30}}), Catch::Contains("distances >= 0"));
  CHECK_THROWS_WITH(CalibratedProgress(ProgressRange{{std::nan(""), 18}, {14, 13}, {30, 30}}),
                    Catch::Contains("motion 0") && Catch::Contains("finite"));
  CHECK_THROWS_WITH(CalibratedProgress(ProgressRange{{24, 18}, {14}, {30, 30}}),
                    Catch::Contains("2 starts, 1 ends and 2 video counts"));
  // Given the schema's names, the check names the motion; a motion past the names keeps its index alone.
  const std::vector<std::string> names{"reach the blue block", "lift the grasped blue block"};
  CHECK_THROWS_WITH(check_progress_range(ProgressRange{{24, 12}, {14, 13}, {30, 30}}, "who", names),
                    Catch::StartsWith("who: motion 1 (\"lift the grasped blue block\") starts at distance 12"));
  CHECK_THROWS_WITH(check_progress_range(ProgressRange{{24, 18, 9}, {14, 13, 9}, {30, 30, 30}}, "who", names),
                    Catch::StartsWith("who: motion 2 starts at distance 9"));
}

TEST_CASE("SelectedProgress reads the chosen motions by one rule and the others by another", "[learn][validation]") {
  const CalibratedProgress calibrated(ProgressRange{{24, 18, 30}, {14, 13, 10}, {30, 30, 30}});
  const WellPosedProgress paper{36};
  const SelectedProgress progress(calibrated, paper, {false, true, false});
  static_assert(MotionAwareProgress<SelectedProgress<CalibratedProgress, WellPosedProgress>>);
  CHECK(progress(-15.5f, 1) == Approx(0.5f));  // motion 1 calibrated: 18 to 13
  CHECK(progress(-15.5f, 1) == calibrated(-15.5f, 1));
  CHECK(progress(-18, 0) == Approx(0.5f));  // motions 0 and 2 the paper's: 1 - 18/36
  CHECK(progress(-18, 0) == paper(-18));
  CHECK(progress(-9, 2) == paper(-9));
  CHECK(progress(-9, 2) != calibrated(-9, 2));
  CHECK_THROWS_WITH(progress(-1, 3), Catch::Contains("motion 3 is outside the 3 motions"));
  CHECK_THROWS_WITH(progress(-1, -2), Catch::Contains("motion -2"));
  // A rule reading S alone and one reading the motion, either way round.
  const SelectedProgress flipped(paper, calibrated, {false, true, false});
  CHECK(flipped(-15.5f, 1) == paper(-15.5f));
  CHECK(flipped(-15.5f, 0) == calibrated(-15.5f, 0));
}
