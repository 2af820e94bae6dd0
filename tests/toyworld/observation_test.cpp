// Adapters from the toy world to victor::Observation in the paper-sim schema's indices.
#include <catch2/catch.hpp>

#include "observation.hpp"
#include "victor/knowledge/schema_json.hpp"

using namespace victor::toyworld;

TEST_CASE("the toy world's vocabulary maps onto the paper-sim schema by name", "[toyworld][observation]") {
  const auto schema = victor::schemas::paper_sim();
  const SchemaMap map(*schema);
  for (int m = 0; m < motion_count; ++m) CHECK(schema->motions.at(map.motion(Motion(m))) == motion_descriptions[m]);
  WorldStates s{{state::open, state::closed, state::open, state::in_box}};
  const victor::ObjectStates o = map.states(s);
  REQUIRE(o.size() == schema->objects.size());
  for (int k = 0; k < object_count; ++k) {
    const auto& spec = schema->objects.at(map.object(Object(k)));
    CHECK(spec.name == object_names[k]);
    CHECK(spec.states.at(o[map.object(Object(k))]) == state_descriptions[k][s.s[k]]);
  }
}

TEST_CASE("schema states map back to toy-world states", "[toyworld][observation]") {
  const auto schema = victor::schemas::paper_sim();
  const SchemaMap map(*schema);
  for (int d = 0; d < 2; ++d)
    for (int k = 0; k < 3; ++k) {
      const WorldStates s{{d, 1 - d, d, k}};
      CHECK(map.world_states(map.states(s)) == s);
    }
  victor::ObjectStates unknown = map.states(WorldStates{});
  unknown[std::size_t(map.object(Object::light))] = victor::unknown_state;
  CHECK_THROWS_AS(map.world_states(unknown), victor::schema_error);
  CHECK_THROWS_AS(map.world_states(victor::ObjectStates(2)), victor::schema_error);
}

TEST_CASE("a schema without the toy world's names is refused", "[toyworld][observation]") {
  victor::Schema s = *victor::schemas::paper_sim();
  s.motions[3] = "yank the drawer";
  CHECK_THROWS_AS(SchemaMap(s), victor::schema_error);
  s = *victor::schemas::paper_sim();
  s.objects[0].states[1] = "The drawer is ajar";
  CHECK_THROWS_WITH(SchemaMap(s), Catch::Contains("The drawer is open"));
}

TEST_CASE("the observer gives the frame, ground-truth states, boxes and the oracle motion", "[toyworld][observation]") {
  const auto schema = victor::schemas::paper_sim();
  Observer obs(*schema, 64, 64);
  World w;
  w.reset({{state::closed, state::open, state::closed, state::on_table}}, 3);
  const victor::Observation& o = obs.observe(w, true, std::pair{Motion::reach_block, 0.5f});
  CHECK((o.frame.width == 64 && o.frame.height == 64 && o.frame.channels == 3));
  REQUIRE(o.states);
  CHECK(*o.states == obs.map().states(w.states()));
  REQUIRE(o.boxes);
  CHECK(o.boxes->count == schema->objects.size());
  const auto gt = obs.renderer().boxes(w);
  const auto block = std::size_t(obs.map().object(Object::blue_block));
  CHECK(o.boxes->present[block]);
  CHECK(o.boxes->box[block].x0 == gt[int(Object::blue_block)].x0);
  REQUIRE(o.motion);
  CHECK(schema->motions.at(o.motion->motion) == "reach the blue block");
  CHECK(o.motion->progress == 0.5f);
  CHECK(o.task_success);
  CHECK(obs.observe(w).motion == nullptr);
}
