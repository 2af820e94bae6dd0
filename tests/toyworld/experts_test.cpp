// The scripted experts: every motion from random valid starts, every task, the labels of their
// rollouts, arbitrary movements and misordered videos.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "experts.hpp"

using namespace victor::toyworld;

TEST_CASE("every motion expert succeeds from at least 99% of random valid starts", "[toyworld][experts]") {
  constexpr int trials = 200;
  for (int m = 0; m < motion_count; ++m) {
    int ok = 0;
    for (int i = 0; i < trials; ++i) {
      const World start = random_start(Motion(m), 7919 * std::uint64_t(m) + i);
      REQUIRE(can_start(Motion(m), start));
      ok += run_motion(start, Motion(m), 31 * std::uint64_t(i) + 5).success;
    }
    INFO(description(Motion(m)));
    CHECK(ok >= trials * 99 / 100);
  }
}

// handover_start: a motion begins where another object's stage-ending motion left the world.
TEST_CASE("every motion can start where another object's stage has just ended", "[toyworld][experts]") {
  constexpr int trials = 20;
  for (int m = 0; m < motion_count; ++m) {
    INFO(description(Motion(m)));
    int ok = 0;
    for (int i = 0; i < trials; ++i) {
      const World start = handover_start(Motion(m), 104729 * std::uint64_t(m) + i);
      REQUIRE(can_start(Motion(m), start));
      ok += run_motion(start, Motion(m), 31 * std::uint64_t(i) + 5).success;
    }
    CHECK(ok >= trials * 9 / 10);
  }
  // Seeded: the same seed, the same start.
  CHECK(handover_start(Motion::reach_block, 3).gripper().x == handover_start(Motion::reach_block, 3).gripper().x);
  // "reach the blue block" begins at the drawer handle or the box holder it has just moved, or at the button, so
  // the gripper starts far lower and nearer those holders than from random_start's uniform workspace.
  int at_holder = 0, random_at_holder = 0;
  for (std::uint64_t i = 0; i < 40; ++i) {
    auto near_holder = [](const World& w) {
      const Vec3 g = w.gripper();
      return (g - w.handle()).max_abs() <= 0.05 || (g - w.holder()).max_abs() <= 0.08;
    };
    at_holder += near_holder(handover_start(Motion::reach_block, i));
    random_at_holder += near_holder(random_start(Motion::reach_block, i));
  }
  CHECK(at_holder >= 15);
  CHECK(random_at_holder <= 5);
}

// run_decoy: the open gripper retraces a motion video's path, holding nothing, and no object moves.
TEST_CASE("a decoy retraces a motion's gripper path while its object stays put", "[toyworld][experts]") {
  int decoys = 0;
  for (int m = 0; m < motion_count; ++m) {
    const Motion motion = Motion(m);
    INFO(description(motion));
    const Rollout video = run_motion(random_start(motion, 61 + std::uint64_t(m)), motion, 7);
    REQUIRE(video.success);
    if (!has_decoy(motion)) {
      CHECK_THROWS_WITH(run_decoy(video, motion, 1), Catch::Contains("moves no object"));
      continue;
    }
    ++decoys;
    const World &first = video.frames.front(), &last = video.frames.back();
    const double moved = object_of(motion) == Object::blue_block ? (last.block() - first.block()).max_abs()
                         : object_of(motion) == Object::drawer   ? std::abs(last.drawer_opening() - first.drawer_opening())
                                                                 : std::abs(last.lid_opening() - first.lid_opening());
    CHECK(moved > 0.01);  // the motion itself moves its object...
    const Rollout d = run_decoy(video, motion, 5);
    REQUIRE(d.frames.size() == video.frames.size());
    CHECK(d.motion == std::vector<int>(d.frames.size(), -1));
    CHECK(d.progress == std::vector<float>(d.frames.size(), 0.f));
    for (std::size_t t = 0; t < d.frames.size(); ++t) {
      const World& w = d.frames[t];
      CHECK((w.gripper() - video.frames[t].gripper()).max_abs() == 0);
      CHECK_FALSE(w.gripper_closed());
      CHECK_FALSE(w.holding());
      CHECK(w.states() == d.frames.front().states());  // ...the decoy moves none
      CHECK(w.drawer_opening() == d.frames.front().drawer_opening());
      CHECK(w.lid_opening() == d.frames.front().lid_opening());
      CHECK((w.block() - d.frames.front().block()).max_abs() == 0);
    }
    if (object_of(motion) == Object::blue_block) {
      CHECK(d.frames.front().block_support() == state::on_table);
      const Rollout again = run_decoy(video, motion, 5), other = run_decoy(video, motion, 6);
      CHECK((again.frames.front().block() - d.frames.front().block()).max_abs() == 0);  // seeded
      CHECK((other.frames.front().block() - d.frames.front().block()).max_abs() > 0);
    } else {
      CHECK(d.frames.front().drawer_opening() == first.drawer_opening());  // where the video began
      CHECK(d.frames.front().lid_opening() == first.lid_opening());
    }
  }
  CHECK(decoys == 9);  // 4 drawer and box motions, lift, and the 2 moves and 2 places of the block
  CHECK_THROWS_WITH(run_decoy(Rollout{}, Motion::lift_block, 1), Catch::Contains("has no frame"));
}

TEST_CASE("a motion that cannot start is refused", "[toyworld][experts]") {
  World w;
  w.reset({{state::closed, state::closed, state::closed, state::in_box}}, 1);  // block under the lid
  CHECK_FALSE(can_start(Motion::reach_block, w));
  CHECK_FALSE(can_start(Motion::push_drawer, w));  // drawer closed
  CHECK_FALSE(can_start(Motion::pull_drawer, w));  // gripper not at the handle
  CHECK_FALSE(run_motion(w, Motion::reach_block, 1).success);
}

TEST_CASE("every task expert succeeds on all 11 tasks, following Table 7's motions", "[toyworld][experts]") {
  for (int t = 0; t < task_count; ++t) {
    const auto motions = task_motions(t);
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      const Rollout r = run_task(t, seed);
      INFO(task_names[t] << " seed " << seed);
      REQUIRE(r.success);
      CHECK_FALSE(task_success(t, r.frames.front()));
      // The motion labels run through the task's motions in order; progress rises to 1 in each.
      std::size_t next = 0;
      for (std::size_t k = 1; k < r.frames.size(); ++k) {
        if (k == 1 || r.motion[k] != r.motion[k - 1]) {
          REQUIRE(next < motions.size());
          CHECK(r.motion[k] == int(motions[next]));
          if (k > 1) CHECK(r.progress[k - 1] == 1.0f);
          ++next;
        } else {
          CHECK(r.progress[k] > r.progress[k - 1]);
        }
      }
      CHECK(next == motions.size());
      CHECK(r.progress.back() == 1.0f);
    }
  }
}

TEST_CASE("along a task expert's rollout the first unmet stage runs through the stages in order", "[toyworld][tasks]") {
  for (int t = 0; t < task_count; ++t) {
    const auto& stages = task(t).stages;
    auto stage_of = [&](Motion m) {  // the position of the stage the motion belongs to; the count if none
      std::size_t s = 0;
      while (s < stages.size() &&
             std::find(stages[s].motions.begin(), stages[s].motions.end(), m) == stages[s].motions.end())
        ++s;
      return s;
    };
    const Rollout r = run_task(t, 7);
    INFO(task_names[t]);
    REQUIRE(r.success);
    CHECK(first_unmet_stage(t, r.frames.front()) == std::optional<std::size_t>(0));
    CHECK_FALSE(first_unmet_stage(t, r.frames.back()));
    CHECK_FALSE(task_motion_at(t, r.frames.back()));
    std::size_t last = 0;
    for (std::size_t k = 0; k + 1 < r.frames.size(); ++k) {
      INFO("frame " << k);
      const auto s = first_unmet_stage(t, r.frames[k]);
      CHECK(!s == task_success(t, r.frames[k]));
      if (!s) continue;  // an expert may carry its last motion on past the goal
      CHECK(*s >= last);  // a met stage stays met
      last = *s;
      // The expert works on that stage or finishes a motion of an earlier one, and the oracle reads the world
      // within that stage.
      CHECK(stage_of(Motion(r.motion[k + 1])) <= *s);
      CHECK(stage_of(task_motion_at(t, r.frames[k])->first) == *s);
    }
    CHECK(last == stages.size() - 1);
  }
}

TEST_CASE("task success predicates follow Table 8", "[toyworld][tasks]") {
  const int open_drawer = task_index("open the drawer"), reach = task_index("reach the blue block");
  World w;
  w.reset(task(open_drawer).initial, 3);
  CHECK_FALSE(task_success(open_drawer, w));
  w.reset({{state::open, state::closed, state::closed, state::on_table}}, 3);
  CHECK(task_success(open_drawer, w));
  CHECK_FALSE(task_success(reach, w));
  CHECK_THROWS_AS(task_index("open the fridge"), victor::schema_error);
  CHECK_THROWS_WITH(task_index("open the fridge"), Catch::Contains("open the box then open the light then pick the blue block"));
}

TEST_CASE("the labels agree with the world state at every frame", "[toyworld][experts]") {
  // A rollout's motion label at frame t is the motion whose precondition held when it started, and
  // object states only change in the motions that act on them.
  for (int t = 0; t < task_count; ++t) {
    const Rollout r = run_task(t, 42);
    REQUIRE(r.success);
    for (std::size_t k = 1; k < r.frames.size(); ++k) {
      const WorldStates a = r.frames[k - 1].states(), b = r.frames[k].states();
      const Object acted = object_of(Motion(r.motion[k]));
      for (int o = 0; o < object_count; ++o)
        if (Object(o) != acted) CHECK(a.s[o] == b.s[o]);
      if (r.motion[k] != r.motion[k - 1]) CHECK(can_start(Motion(r.motion[k]), r.frames[k - 1]));
    }
  }
}

TEST_CASE("arbitrary movements achieve nothing", "[toyworld][experts]") {
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const Rollout r = run_arbitrary(seed, 20);
    REQUIRE(r.frames.size() == 21);
    for (const World& w : r.frames) {
      CHECK(w.states() == r.frames.front().states());
      CHECK(w.drawer_opening() == r.frames.front().drawer_opening());
      CHECK(w.lid_opening() == r.frames.front().lid_opening());
      CHECK_FALSE(w.holding());
    }
    for (int m : r.motion) CHECK(m == -1);
    CHECK((r.frames.back().gripper() - r.frames.front().gripper()).max_abs() > 0);
  }
}

TEST_CASE("misordered videos perform a later stage first and never reach the next stage", "[toyworld][experts]") {
  const auto cases = misordered_cases();
  bool paper_case = false;  // Appendix B.1: "reach the blue block" for the light-drawer-reach task
  for (const auto& c : cases) {
    const auto& spec = task(c.task);
    REQUIRE(c.stage >= 1);
    if (spec.name == "open the light then open the drawer then reach the blue block" && c.motions.size() == 1 &&
        c.motions[0] == Motion::reach_block)
      paper_case = true;
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      const Rollout r = run_misordered(c, seed);
      REQUIRE(r.success);
      CHECK(r.frames.front().states() == spec.initial);
      CHECK_FALSE(stage_goal(spec.stages[0].kind, r.frames.back()));
    }
  }
  CHECK(paper_case);
  CHECK(cases.size() >= 5);
}
