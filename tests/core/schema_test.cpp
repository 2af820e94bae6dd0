// The built-in schemas and user schemas read from JSON.
#include <catch2/catch.hpp>

#include <victor/knowledge.hpp>

using namespace victor;
using Catch::Matchers::Contains;

namespace {
std::string error_of(const std::string& json) {
  try {
    schema_from_json(json, "my-schema");
  } catch (const error& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST_CASE("paper-sim has the prompt's objects, states and 15 motions", "[schema]") {
  const Schema& s = *schemas::paper_sim();
  CHECK(s.object_names() == std::vector<std::string>{"drawer", "box", "light", "blue_block"});
  CHECK(s.motions.size() == 15);
  CHECK(s.objects[s.object_index("blue_block")].states.size() == 3);
  CHECK(s.motion_names(s.object_index("light")) == std::vector<std::string>{"reach and push down the button"});
  // Table 7's variants are aliases of the prompt's strings.
  CHECK(s.motion_index("reach the closed drawer handle top") == s.motion_index("reach the closed drawer holder top"));
  CHECK(s.motion_index("reach the opened drawer handle top") == s.motion_index("reach the open drawer holder top"));
  // Table 7's nine stages plus "move the blue block to the table".
  CHECK(s.stages.size() == 10);
  CHECK(s.find_stage("move the blue block to the table"));
  for (const auto& t : s.stages)
    for (MotionId m : t.motions) CHECK(s.motion_object[m] == t.object);
  const auto d = s.default_states();
  CHECK(s.objects[0].states[d[0]] == "The drawer is closed");
  CHECK(s.objects[3].states[d[3]] == "The blue block is on the table");
  CHECK_THAT(std::string([&] {
               try {
                 s.motion_index("fly");
               } catch (const schema_error& e) {
                 return std::string(e.what());
               }
               return std::string();
             }()),
             Contains("unknown motion \"fly\"") && Contains("pull the drawer out"));
}

TEST_CASE("xskill has Table 10's four motions", "[schema]") {
  const Schema& s = *schemas::xskill();
  CHECK(s.motions.size() == 4);
  CHECK(s.stages.size() == 4);
  CHECK(s.find_stage("move the cloth into the sink"));
  CHECK(s.find_motion("grab the cloth and release it into the sink"));
}

TEST_CASE("user schemas are validated with clear errors", "[schema][errors]") {
  const std::string ok = R"({"name": "mine", "objects": [{"name": "door", "states": ["shut", "ajar"],
    "motions": ["swing the door"]}], "stages": [{"name": "open the door", "object": "door",
    "preconditions": [{"door": "shut"}], "effects": {"door": "ajar"}, "motions": ["swing the door"]}]})";
  const Schema s = schema_from_json(ok);
  CHECK(s.stages[0].effects == Conditions{{0, 1}});
  CHECK(decompose(std::make_shared<Schema>(s), "please open the door").stage_count() == 1);
  CHECK_THAT(error_of("{"), Contains("my-schema: not valid JSON"));
  CHECK_THAT(error_of("[]"), Contains("expected a JSON object"));
  CHECK_THAT(error_of(R"({"name": "x"})"), Contains("missing field \"objects\""));
  CHECK_THAT(error_of(R"({"name": "x", "objects": []})"), Contains("expected 1..16 objects"));
  CHECK_THAT(error_of(R"({"name": "x", "objects": [{"name": "a", "states": [], "motions": []}], "stages": []})"),
             Contains("objects[0].states"));
  CHECK_THAT(error_of(R"({"name": "x", "objects": [{"name": "a", "states": ["s"], "default": "t", "motions": []}],
                          "stages": []})"),
             Contains("objects[0].default") && Contains("unknown state \"t\""));
  CHECK_THAT(error_of(R"({"name": "x", "objects": [{"name": "a", "states": ["s"], "motions": ["m"]},
                          {"name": "b", "states": ["s"], "motions": ["n"]}],
                          "stages": [{"name": "st", "object": "a", "motions": ["n"]}]})"),
             Contains("stages[0].motions") && Contains("belongs to \"b\""));
  CHECK_THAT(error_of(R"({"name": "x", "objects": [{"name": "a", "states": ["s"], "motions": ["m", "m"]}],
                          "stages": []})"),
             Contains("listed twice"));
  CHECK_THROWS_AS(schema_from_file("/nonexistent/schema.json"), io_error);
}
