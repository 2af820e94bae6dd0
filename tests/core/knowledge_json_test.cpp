// Reading LLM output (the appendix prompt's JSON, with what LLMs really emit), strict validation
// against the schema, and the canonical writer.
#include <catch2/catch.hpp>

#include <victor/knowledge.hpp>

using namespace victor;
using Catch::Matchers::Contains;

namespace {

// The paper's first worked example, verbatim in structure: ``` fence, "interated_object", missing
// commas after it and inside the last motion list, trailing commas.
constexpr const char* paper_example_1 = R"(Output:
```json
{
	"interact_objects": ["drawer", "box", "blue_block"],
	"stages": [
		{
			"name": "open the drawer",
			"interated_object": "drawer"
			"environment": {
				"drawer": "The drawer is closed",
				"box": "The box is closed",
				"light": "The light is closed",
				"blue_block": "The blue block is in the drawer"
			}
			"motions": [
				"reach the closed drawer holder top", 
				"pull the drawer out"
			],
		},
		{
			"name": "open the box",
			"interated_object": "box"
			"environment": {
				"drawer": "The drawer is open",
				"box": "The box is closed",
				"light": "The light is closed",
				"blue_block": "The blue block is in the drawer"
			}
			"motions": [
				"reach the box holder back",
				"slide the box holder forward"
			],
		},
		{
			"name": "move the blue block to the table",
			"interated_object": "blue_block"
			"environment": {
				"drawer": "The drawer is open",
				"box": "The box is open",
				"light": "The light is closed",
				"blue_block": "The blue block is in the drawer"
			},
			"motions": [
				"reach the blue block", 
				"lift the grasped blue block",
				"move the blue block to the top of the table"
				"place the blue block down to the table"
			]
		}
	]
}
```)";

constexpr const char* paper_example_2 = R"(```json
{
	"interact_objects": ["blue_block"],
	"stages": [
		{
			"name": "move the blue block to the table",
			"interated_object": "blue_block"
			"environment": {
				"drawer": "The drawer is open",
				"box": "The box is open",
				"light": "The light is open",
				"blue_block": "The blue block is in the drawer"
			},
			"motions": [
				"reach the blue block", 
				"lift the grasped blue block",
				"move the blue block to the top of the table"
				"place the blue block down to the table"
			]
		}
	]
}
```)";

ObjectStates states_of(const Schema& s, std::initializer_list<std::pair<const char*, const char*>> items) {
  ObjectStates st = s.default_states();
  for (auto [o, v] : items) st[s.object_index(o)] = s.state_index(s.object_index(o), v);
  return st;
}

std::string error_of(const std::string& text) {
  try {
    read_knowledge(text, schemas::paper_sim());
  } catch (const error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string one_stage(const std::string& object, const std::string& environment, const std::string& motions) {
  return R"({"stages": [{"name": "s", "interacted_object": ")" + object + R"(", "environment": )" + environment +
         R"(, "motions": )" + motions + "}]}";
}

const std::string full_env =
    R"({"drawer": "The drawer is closed", "box": "The box is closed", "light": "The light is closed", "blue_block": "The blue block is on the table"})";

}  // namespace

TEST_CASE("the paper's worked examples are read and equal the offline decomposition", "[knowledge][golden]") {
  const auto s = schemas::paper_sim();
  const Schema& sc = *s;
  SECTION("example 1") {
    const auto initial = states_of(sc, {{"blue_block", "The blue block is in the drawer"}});
    const auto expected =
        decompose(s, "open the drawer then open the box then move the blue block to the table", initial);
    const auto read = read_knowledge(paper_example_1, s, expected.instruction);
    CHECK(read == expected);
    REQUIRE(read.stages.size() == 3);
    CHECK(sc.motions[read.stages[2].motions[3]] == "place the blue block down to the table");
    CHECK(read.goal[sc.object_index("blue_block")] == sc.state_index(sc.object_index("blue_block"),
                                                                     "The blue block is on the table"));
  }
  SECTION("example 2") {
    const auto initial = states_of(sc, {{"drawer", "The drawer is open"}, {"box", "The box is open"},
                                        {"light", "The light is open"}, {"blue_block", "The blue block is in the drawer"}});
    const auto expected = decompose(s, "move the blue block to the table", initial);
    CHECK(read_knowledge(paper_example_2, s, expected.instruction) == expected);
  }
}

TEST_CASE("canonical JSON round-trips and is valid JSON", "[knowledge]") {
  const auto s = schemas::paper_sim();
  for (const char* task : {"open the box then open the light then open the drawer then reach the blue block",
                           "open the drawer then move the blue block to the drawer", "pick the blue block"}) {
    const auto k = decompose(s, task);
    const std::string text = write_knowledge(k);
    CHECK_NOTHROW(nlohmann::json::parse(text));  // strict JSON
    CHECK(read_knowledge(text, s) == k);
    CHECK(write_knowledge(read_knowledge(text, s)) == text);
  }
}

TEST_CASE("LLM quirks are accepted: comments, trailing commas, duplicate environment, prose", "[knowledge]") {
  const std::string text = R"(Sure! Here is the decomposition you asked for.
```json
{
  // the prompt's own template repeats "environment"
  "interact_objects": ["drawer",],
  "stages": [
    {
      "name": "open the drawer",
      "interated_object": "drawer"
      "environment": {"drawer": "The drawer is closed", "box": "The box is closed",},
      "environment": {"light": "The light is closed", "blue_block": "The blue block is on the table"},
      "motions": ["reach the closed drawer handle top", /* Table 7's name */ "pull the drawer out",],
    },
  ],
}
```
Let me know if you need anything else.)";
  const auto k = read_knowledge(text, schemas::paper_sim(), "open the drawer");
  CHECK(k == decompose(schemas::paper_sim(), "open the drawer"));
}

TEST_CASE("validation errors name the stage, the field and the allowed values", "[knowledge][errors]") {
  CHECK_THAT(error_of(one_stage("drawr", full_env, R"(["pull the drawer out"])")),
             Contains("stages[0].interacted_object") && Contains("drawr") && Contains("\"blue_block\""));
  CHECK_THAT(error_of(one_stage("drawer", R"({"drawer": "The drawer is ajar"})", R"(["pull the drawer out"])")),
             Contains("stages[0].environment.drawer") && Contains("ajar") && Contains("The drawer is open"));
  CHECK_THAT(error_of(one_stage("drawer", R"({"drawer": "The drawer is closed"})", R"(["pull the drawer out"])")),
             Contains("stages[0].environment") && Contains("missing \"box\""));
  CHECK_THAT(error_of(one_stage("drawer", R"({"table": "x"})", "[]")), Contains("unknown object \"table\""));
  CHECK_THAT(error_of(one_stage("drawer", full_env, R"(["dance"])")),
             Contains("stages[0].motions[0]") && Contains("unknown motion \"dance\"") &&
                 Contains("pull the drawer out"));
  CHECK_THAT(error_of(one_stage("drawer", full_env, R"(["pull the drawer out", "reach the blue block"])")),
             Contains("stages[0].motions[1]") && Contains("is a motion of \"blue_block\"") &&
                 Contains("reach the closed drawer holder top"));
  CHECK_THAT(error_of(one_stage("drawer", full_env, "[]")), Contains("stages[0].motions") && Contains("allowed"));
  CHECK_THAT(error_of(R"({"stages": []})"), Contains("stages: the list is empty"));
  CHECK_THAT(error_of(R"({"interact_objects": []})"), Contains("stages"));
  const std::string stage = R"({"name": "s", "interacted_object": "drawer", "environment": )" + full_env +
                            R"(, "motions": ["pull the drawer out"]})";
  CHECK_THAT(error_of(R"({"stages": [)" + stage + "," + stage + "]}"),
             Contains("stages[1].interacted_object") && Contains("adjacent stages"));
  CHECK_THAT(error_of(R"({"interact_objects": ["box"], "stages": [)" + stage + "]}"),
             Contains("interact_objects") && Contains("\"drawer\""));
}

TEST_CASE("malformed LLM output gives a parse error with its position", "[knowledge][errors]") {
  CHECK_THROWS_AS(read_knowledge("", schemas::paper_sim()), parse_error);
  CHECK_THROWS_AS(read_knowledge("I cannot help with that.", schemas::paper_sim()), parse_error);
  CHECK_THAT(error_of("{\"stages\": [ {\"name\": \"open"), Contains("unterminated string"));
  CHECK_THAT(error_of("{\"stages\": @}"), Contains("line 1 column 12") && Contains("expected a value"));
  CHECK_THAT(error_of("{\"stages\" []}"), Contains("expected ':'"));
  CHECK_THAT(error_of("[1, 2"), Contains("unterminated list"));
  CHECK_THAT(error_of("{\"a\": \"\\uD800\"}"), Contains("surrogate"));
  CHECK_THAT(error_of("{\"a\": \"caf\xC3\"}"), Contains("invalid UTF-8 at byte"));
  CHECK_THAT(error_of(std::string(10000, '[')), Contains("nesting deeper than"));
  CHECK_THAT(error_of("[\"stages\"]"), Contains("expected a JSON object"));
  // A huge but well-formed answer is read without trouble and then rejected by the schema.
  std::string huge = "{\"stages\": [";
  for (int i = 0; i < 20000; ++i) huge += one_stage("drawer", full_env, R"(["pull the drawer out"])") + ",";
  CHECK_THAT(error_of(huge + "]}"), Contains("stages[0]"));
}
