// Motion selection rules (§4.3 motion*): the paper's per-frame argmax and FilteredSelection, whose belief over a
// stage's candidates is a forward filter of a sticky Markov chain, optionally reading a stage's motions in their
// order. The expected beliefs are worked by hand below.
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include "victor/motion/selection.hpp"

using namespace victor;

TEST_CASE("PerFrameSelection is the argmax of the frame's similarities", "[core][selection]") {
  PerFrameSelection select;
  PerFrameSelection::state_type st;
  const std::array<float, 3> s{-3.0f, -1.0f, -2.0f};
  CHECK(select(s, 0, st) == 1);
  const std::array<float, 3> t{-0.5f, -1.0f, -2.0f};
  CHECK(select(t, 0, st) == 0);  // nothing remembered
}

TEST_CASE("FilteredSelection keeps its motion through one ambiguous frame and follows a lasting change",
          "[core][selection]") {
  const FilteredSelection select{.stickiness = 0.8f, .temperature = 1.0f};
  FilteredSelection::state_type st;
  const std::array<float, 2> first{-1.0f, -4.0f};  // clearly candidate 0
  const std::array<float, 2> slightly_second{-1.5f, -1.0f};
  CHECK(select(first, 0, st) == 0);
  // Uniform start: belief = softmax(s) = (1, e^-3) / (1 + e^-3).
  const float b0 = 1.0f / (1.0f + std::exp(-3.0f));
  REQUIRE(st.belief.size() == 2);
  CHECK(st.belief[0] == Approx(b0));
  // One frame that slightly favours candidate 1 is not enough to leave candidate 0: prior (0.8 b0 + 0.2 / 2),
  // evidence (e^-0.5, 1).
  CHECK(select(slightly_second, 0, st) == 0);
  const float p0 = 0.8f * b0 + 0.1f, p1 = 1 - p0;
  CHECK(st.belief[0] == Approx(p0 * std::exp(-0.5f) / (p0 * std::exp(-0.5f) + p1)));
  // The per-frame rule would have switched on that frame.
  PerFrameSelection::state_type none;
  CHECK(PerFrameSelection{}(slightly_second, 0, none) == 1);
  // The evidence keeps favouring candidate 1: within a few frames it wins.
  int frames = 0;
  while (select(slightly_second, 0, st) == 0) REQUIRE(++frames < 10);
  CHECK(frames >= 1);
  CHECK(st.belief[1] > 0.5f);
}

TEST_CASE("FilteredSelection with stickiness 0 is the per-frame argmax", "[core][selection]") {
  const FilteredSelection memoryless{.stickiness = 0.0f};
  FilteredSelection::state_type st;
  PerFrameSelection::state_type none;
  const std::array<std::array<float, 3>, 4> frames{{{-1, -2, -3}, {-2.5f, -2, -3}, {-3, -2.9f, -1}, {-1, -1.1f, -5}}};
  for (const auto& s : frames) CHECK(memoryless(s, 0, st) == PerFrameSelection{}(s, 0, none));
}

TEST_CASE("FilteredSelection restarts on a new stage and refuses a stickiness of 1 or below 0",
          "[core][selection]") {
  FilteredSelection select;
  FilteredSelection::state_type st;
  const std::array<float, 2> a{0.0f, -6.0f};
  for (int i = 0; i < 5; ++i) CHECK(select(a, 0, st) == 0);
  // Stage 1 has three candidates; its first frame is judged on its own, as after a reset.
  const std::array<float, 3> b{-2.0f, -1.0f, -3.0f};
  CHECK(select(b, 1, st) == 1);
  CHECK(st.stage == 1);
  CHECK(st.belief.size() == 3);
  // A single candidate is always chosen.
  const std::array<float, 1> one{-9.0f};
  CHECK(select(one, 2, st) == 0);
  CHECK(st.belief[0] == Approx(1.0f));

  for (const float p : {1.0f, -0.1f, NAN}) {
    FilteredSelection bad{.stickiness = p};
    FilteredSelection::state_type fresh;
    CHECK_THROWS_WITH(bad(a, 0, fresh), Catch::Contains("stickiness"));
  }
  FilteredSelection cold{.temperature = 0.0f};
  FilteredSelection::state_type fresh;
  CHECK_THROWS_WITH(cold(a, 0, fresh), Catch::Contains("temperature"));
}

TEST_CASE("FilteredSelection in_order reads a stage's motions in order", "[core][selection]") {
  const FilteredSelection ordered{.stickiness = 0.0f, .in_order = true};
  FilteredSelection::state_type st;
  using Frame = std::array<float, 4>;
  const Frame last{-4.0f, -3.0f, -2.0f, -1.0f}, first{-1.0f, -2.0f, -3.0f, -4.0f}, second{-2.0f, -1.0f, -3.0f, -4.0f},
      third{-4.0f, -2.0f, -1.0f, -3.0f};
  struct Step {
    const Frame* frame;
    StageIndex stage;
    int motion;  // motion* expected
  };
  const std::vector<Step> steps = {
      // Frames read as the stage's last motion, then its second: motion* waits at the first until the rule reads it.
      {&last, 0, 0}, {&second, 0, 0}, {&first, 0, 0},
      // Then it follows the rule one motion ahead at most, holding its reading when the rule skips one.
      {&last, 0, 0}, {&second, 0, 1}, {&last, 0, 1}, {&third, 0, 2}, {&last, 0, 3},
      // Back to any earlier motion at once, and forward again to any motion up to one past the furthest read.
      {&first, 0, 0}, {&last, 0, 3},
      // A new stage starts over.
      {&third, 1, 0}, {&first, 1, 0}, {&third, 1, 0}};
  for (std::size_t k = 0; k < steps.size(); ++k) {
    INFO("frame " << k);
    CHECK(ordered(*steps[k].frame, steps[k].stage, st) == steps[k].motion);
  }
  FilteredSelection::state_type free;  // without it the frame is read on its own
  CHECK(FilteredSelection{.stickiness = 0.0f}(third, 1, free) == 2);
}

TEST_CASE("FilteredSelection in_order with advance_bar steps past the furthest motion read only once a frame read "
          "it within its bar",
          "[core][selection]") {
  // The stage's candidates are the schema's motions 10..13, whose bars are distances 5, 6, 7 and 8.
  std::vector<float> bar(14, 0.0f);
  bar[10] = 5, bar[11] = 6, bar[12] = 7, bar[13] = 8;
  const FilteredSelection gated{.stickiness = 0.0f, .in_order = true, .advance_bar = bar};
  FilteredSelection::state_type st;
  using Frame = std::array<float, 4>;
  const Frame first{-1.0f, -2.0f, -3.0f, -4.0f}, second{-2.0f, -1.0f, -3.0f, -4.0f},
      third{-3.0f, -2.0f, -1.0f, -4.0f}, fourth{-4.0f, -3.0f, -2.0f, -1.0f};
  constexpr float unread = -std::numeric_limits<float>::infinity();  // no motion confident
  struct Step {
    const Frame* frame;
    StageIndex stage;
    int motion;  // motion* expected
    float s;     // S(p, l^b) the evaluator then reports at motion* b
  };
  const std::vector<Step> steps = {
      // The first motion is entered at once; the second waits for a frame read within the first's bar (5).
      {&first, 0, 0, -9.0f}, {&second, 0, 0, -5.0f}, {&second, 0, 1, -10.0f},
      // Once a frame read the second within its bar (6), a farther frame does not undo it: the third may come.
      {&third, 0, 1, -6.0f}, {&second, 0, 1, -30.0f}, {&third, 0, 2, unread},
      // A frame read as no motion, or short of the bar (7), leaves the third undone: the fourth is held. Nor does
      // reading an earlier motion, however near, do it.
      {&fourth, 0, 2, -7.5f}, {&first, 0, 0, 0.0f}, {&fourth, 0, 0, 0.0f},
      // Back at the third and read within its bar, the fourth follows, even from an earlier motion.
      {&third, 0, 2, -7.0f}, {&first, 0, 0, 0.0f}, {&fourth, 0, 3, -20.0f},
      // A new stage is entered at its first motion, then waits for its bar again.
      {&second, 1, 0, 0.0f}, {&first, 1, 0, -9.0f}, {&second, 1, 0, -5.0f}, {&second, 1, 1, 0.0f}};
  for (std::size_t k = 0; k < steps.size(); ++k) {
    INFO("frame " << k);
    const int read = gated(*steps[k].frame, steps[k].stage, st);
    CHECK(read == steps[k].motion);
    gated.progressed(steps[k].s, victor::MotionId(10 + read), st);
  }
  // The bar is indexed by the schema's MotionId, which must be one of its motions.
  CHECK_THROWS_WITH(gated.progressed(0.0f, 14, st), Catch::Contains("motion 14 is outside the 14 motions"));
  // Without in_order the bar has no order to hold: refused at the first frame.
  const FilteredSelection unordered{.advance_bar = bar};
  FilteredSelection::state_type fresh;
  CHECK_THROWS_WITH(unordered(first, 0, fresh), Catch::Contains("advance_bar needs in_order"));
  // Without a bar, progressed() changes nothing: the second follows at once.
  const FilteredSelection open{.stickiness = 0.0f, .in_order = true};
  FilteredSelection::state_type free;
  CHECK(open(first, 0, free) == 0);
  open.progressed(-100.0f, 10, free);
  CHECK(open(second, 0, free) == 1);
}

TEST_CASE("FilteredSelection's lapse_bar un-meets the bar of a motion read farther than it", "[core][selection]") {
  // Motions 10 and 11: bars 5 and 6, lapsing beyond 8 and 9.
  std::vector<float> bar(14, 0.0f), lapse(14, 0.0f);
  bar[10] = 5, bar[11] = 6, lapse[10] = 8, lapse[11] = 9;
  const FilteredSelection gated{.stickiness = 0.0f, .in_order = true, .advance_bar = bar, .lapse_bar = lapse};
  using Frame = std::array<float, 2>;
  const Frame first{-1.0f, -2.0f}, second{-2.0f, -1.0f};
  constexpr float unread = -std::numeric_limits<float>::infinity();
  struct Step {
    const Frame* frame;
    int motion;  // motion* expected
    float s;     // S(p, l^b) reported at motion* b
  };
  const std::vector<Step> steps = {
      // Met at 5, then lapsed by a frame read at 9 (beyond 8): the second is held.
      {&first, 0, -5.0f}, {&first, 0, -9.0f}, {&second, 0, -7.0f},
      // 7 lies between the bar and the lapse: still unmet. Met again at 4; a frame between, or read as no
      // motion, keeps it met, so the second follows.
      {&second, 0, -4.0f}, {&first, 0, -7.5f}, {&first, 0, unread}, {&second, 1, -20.0f}};
  FilteredSelection::state_type st;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    INFO("frame " << k);
    const int read = gated(*steps[k].frame, 0, st);
    CHECK(read == steps[k].motion);
    gated.progressed(steps[k].s, victor::MotionId(10 + read), st);
  }
  // Without it (the sticky bar), the frame read at 9 leaves the bar met: the second follows at frame 2.
  FilteredSelection sticky = gated;
  sticky.lapse_bar.clear();
  FilteredSelection::state_type once;
  for (const float s : {-5.0f, -9.0f}) {
    CHECK(sticky(first, 0, once) == 0);
    sticky.progressed(s, 10, once);
  }
  CHECK(sticky(second, 0, once) == 1);
  FilteredSelection misfit = gated;
  misfit.lapse_bar.resize(3);
  FilteredSelection::state_type fresh;
  CHECK_THROWS_WITH(misfit(first, 0, fresh), Catch::Contains("lapse_bar has 3 motions, expected advance_bar's 14"));
  // A lapse nearer the text than its bar is refused, naming the motion: at the bar itself it is read.
  FilteredSelection inside = gated;
  inside.lapse_bar[11] = 5.5f;
  CHECK_THROWS_WITH(inside(first, 0, fresh), Catch::Contains("motion 11's lapse_bar 5.5") &&
                                                 Catch::Contains("inside its advance_bar 6"));
  inside.lapse_bar[11] = 6;
  CHECK_NOTHROW(inside(first, 0, fresh));
}

TEST_CASE("advance_bars puts each motion's bar a fraction of the way from its measured start to its end",
          "[core][selection]") {
  const ProgressRange range{.start = {20, 30}, .end = {10, 14}, .videos = {3, 4}};
  CHECK(advance_bars(range, 1.0f) == std::vector<float>{10, 14});  // the mean end
  CHECK(advance_bars(range, 0.75f) == std::vector<float>{12.5f, 18});
  for (const float p : {0.0f, 1.5f, std::numeric_limits<float>::quiet_NaN()})
    CHECK_THROWS_WITH(advance_bars(range, p), Catch::Contains("expected a value in (0, 1]"));
  ProgressRange unmeasured = range;
  unmeasured.videos[1] = 0, unmeasured.start[1] = unmeasured.end[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(advance_bars(unmeasured, 0.5f), Catch::Contains("advance_bars: motion 1 has no video"));
  ProgressRange flat = range;
  flat.end[0] = 20;
  CHECK_THROWS_WITH(advance_bars(flat, 0.5f), Catch::Contains("advance_bars: motion 0 starts at distance 20"));
}

TEST_CASE("with_advance_bars sets the bars for a progress above 0 and leaves the selection alone at 0",
          "[core][selection]") {
  const ProgressRange range{.start = {20, 30}, .end = {10, 14}, .videos = {3, 4}};
  FilteredSelection in_order;
  in_order.in_order = true, in_order.stickiness = 0.25f;
  const FilteredSelection barred = with_advance_bars(in_order, range, 0.75f);
  CHECK(barred.advance_bar == std::vector<float>{12.5f, 18});
  CHECK((barred.in_order && barred.stickiness == 0.25f));  // the rest is kept
  CHECK(with_advance_bars(in_order, range, 0.0f).advance_bar.empty());
  CHECK_THROWS_WITH(with_advance_bars(in_order, range, -0.5f), Catch::Contains("expected a value in (0, 1]"));
  // The lapse a quarter of the way: 10 + 0.75 * 10 and 14 + 0.75 * 16.
  const FilteredSelection lapsing = with_advance_bars(in_order, range, 0.75f, 0.25f);
  CHECK(lapsing.advance_bar == std::vector<float>{12.5f, 18});
  CHECK(lapsing.lapse_bar == std::vector<float>{17.5f, 26});
  CHECK(with_advance_bars(in_order, range, 0.75f).lapse_bar.empty());
  for (const float bar : {0.0f, 0.25f, 0.2f}) {
    INFO(bar);
    CHECK_THROWS_WITH(with_advance_bars(in_order, range, bar, 0.25f), Catch::Contains("needs a progress above it"));
  }
}
