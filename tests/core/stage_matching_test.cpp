// Stage matching (§4.2): the paper's exact rule and the robust rule for real detectors.
#include <catch2/catch.hpp>

#include <victor/victor.hpp>

using namespace victor;

namespace {

struct Fixture {
  std::shared_ptr<const Schema> s = schemas::paper_sim();
  ObjectId drawer = s->object_index("drawer"), light = s->object_index("light");
  TaskKnowledge k = decompose(s, "open the light then open the drawer then reach the blue block");

  ObjectStates with(std::initializer_list<std::pair<ObjectId, StateId>> changes) const {
    ObjectStates st = s->default_states();
    for (auto [o, v] : changes) st[o] = v;
    return st;
  }
};

}  // namespace

TEST_CASE("ExactMatch: all states equal a stage's environment", "[stage]") {
  Fixture f;
  const ExactMatch rule;
  ExactMatch::state_type st;
  CHECK(rule.match(f.k, f.with({}), st) == 0);
  CHECK(rule.match(f.k, f.with({{f.light, 1}}), st) == 1);
  CHECK(rule.match(f.k, f.with({{f.light, 1}, {f.drawer, 1}}), st) == 2);
  // No stage has the drawer open with the light off: the paper sends it to the initial stage.
  CHECK(rule.match(f.k, f.with({{f.drawer, 1}}), st) == 0);
  // An unknown state matches nothing exactly.
  auto unknown = f.with({{f.light, 1}});
  unknown[f.drawer] = unknown_state;
  CHECK(rule.match(f.k, unknown, st) == 0);
}

TEST_CASE("ExactMatch reports the goal environment as #stages, earliest stage on ties", "[stage]") {
  Fixture f;
  const ExactMatch rule;
  ExactMatch::state_type st;
  const auto k = decompose(f.s, "open the drawer then open the light");
  CHECK(rule.match(k, k.goal, st) == 2);
  // "open the box then pick the blue block": picking changes no state, so stage 1's environment is
  // also the goal's; the rule stays at stage 1 and the motions carry the rest of the progress.
  const auto pick = decompose(f.s, "open the box then pick the blue block");
  REQUIRE(pick.goal == pick.stages[1].environment);
  CHECK(rule.match(pick, pick.goal, st) == 1);
}

TEST_CASE("RobustMatch tolerates missing detections and one-frame flicker", "[stage]") {
  Fixture f;
  const RobustMatch rule;  // persistence 2
  RobustMatch::state_type st;
  CHECK(rule.match(f.k, f.with({}), st) == 0);
  // A missed detection of the light keeps stage 0: unknowns never move the stage.
  auto missing = f.with({});
  missing[f.light] = unknown_state;
  CHECK(rule.match(f.k, missing, st) == 0);
  // One flickering frame of "light on" changes nothing; two in a row advance.
  CHECK(rule.match(f.k, f.with({{f.light, 1}}), st) == 0);
  CHECK(rule.match(f.k, f.with({}), st) == 0);
  CHECK(rule.match(f.k, f.with({{f.light, 1}}), st) == 0);
  CHECK(rule.match(f.k, f.with({{f.light, 1}}), st) == 1);
  // Drawer detection lost while at stage 1: stay (stage 1 is still consistent), not back to 0.
  auto lost = f.with({{f.light, 1}});
  lost[f.drawer] = unknown_state;
  CHECK(rule.match(f.k, lost, st) == 1);
  // States that fit no stage keep the current one instead of resetting to 0.
  CHECK(rule.match(f.k, f.with({{f.drawer, 1}}), st) == 1);
  CHECK(rule.match(f.k, f.with({{f.drawer, 1}}), st) == 1);
  // Never ahead of what the states prove: with the drawer unknown, stage 2 is not claimed.
  auto light_only = f.with({{f.light, 1}});
  light_only[f.drawer] = unknown_state;
  RobustMatch::state_type fresh;
  for (int i = 0; i < 3; ++i) CHECK(rule.match(f.k, light_only, fresh) <= 1);
}

TEST_CASE("GroundTruthStates copies the annotation and checks its size", "[stage][errors]") {
  Fixture f;
  const GroundTruthStates gt;
  auto ws = gt.make_workspace(*f.s, 2);
  const ObjectStates st = f.with({{f.light, 1}}), wrong(2);
  std::vector<Observation> obs(2);
  obs[0].states = &st;
  std::vector<ObjectStates> out(2);
  gt.estimate(obs, out, ws);
  CHECK(out[0] == st);
  CHECK(out[1].size() == 4);
  CHECK_FALSE(out[1].known(0));
  obs[1].states = &wrong;
  CHECK_THROWS_AS(gt.estimate(obs, out, ws), shape_error);
}
