// The offline decomposer: the paper's 11 simulated tasks (Tables 1, 2, 8), the 8 XSkill test tasks
// (Table 10), free-form phrasings, and the errors for what it cannot or must not plan.
#include <catch2/catch.hpp>

#include <victor/knowledge.hpp>

#include "support/paper_tasks.hpp"

using namespace victor;
using Catch::Matchers::Contains;

namespace {

std::vector<std::string> stage_names(const TaskKnowledge& k) {
  std::vector<std::string> out;
  for (const auto& s : k.stages) out.push_back(s.name);
  return out;
}

std::string error_of(const std::string& instruction, ObjectStates initial = {}) {
  try {
    decompose(schemas::paper_sim(), instruction, initial);
  } catch (const error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("the 11 simulated tasks decompose into the stages and motion counts of Tables 1 and 2", "[decomposer]") {
  const auto s = schemas::paper_sim();
  for (const auto& c : test::paper_tasks) {
    INFO(c.instruction);
    const auto k = decompose(s, c.instruction, test::initial_states(*s, c));
    CHECK(k.stage_count() == c.stages);
    CHECK(k.total_motions() == c.motions);
    CHECK(k.instruction == c.instruction);
    // Each stage starts where the previous one's effects left the world.
    for (std::size_t i = 1; i < k.stages.size(); ++i) CHECK_FALSE(k.stages[i].environment == k.stages[0].environment);
  }
  const auto k = decompose(s, "open the drawer then move the blue block to the drawer");
  CHECK(stage_names(k) == std::vector<std::string>{"open the drawer", "move the blue block to the drawer"});
  CHECK(s->objects[s->object_index("blue_block")].states[k.goal[s->object_index("blue_block")]] ==
        "The blue block is in the drawer");
}

TEST_CASE("the 8 XSkill test tasks of Table 10 decompose", "[decomposer]") {
  const auto s = schemas::xskill();
  const char* tasks[] = {"close the drawer then move the cloth into the sink then open the light",
                         "close the drawer then move the cloth into the sink then open the oven door",
                         "close the drawer then open the light then move the cloth into the sink",
                         "close the drawer then open the light then open the oven door",
                         "open the light then move the cloth into the sink then open the oven door",
                         "open the light then close the drawer then move the cloth into the sink",
                         "open the light then open the oven door then close the drawer",
                         "open the oven door then open the light then move the cloth into the sink"};
  for (const char* task : tasks) {
    INFO(task);
    const auto k = decompose(s, task);
    REQUIRE(k.stage_count() == 3);
    CHECK(k.total_motions() == 3);
    for (const auto& st : k.stages) CHECK(std::string(task).find(st.name) != std::string::npos);
    CHECK(k.goal != k.stages.back().environment);
  }
}

TEST_CASE("free-form phrasings decompose like the canonical instruction", "[decomposer]") {
  const auto s = schemas::paper_sim();
  const auto canonical = stage_names(decompose(s, "open the light then open the drawer then reach the blue block"));
  for (const char* phrasing : {
           "Open the light, then open the drawer, then reach the blue block.",
           "open the light and then open the drawer and then reach the blue block",
           "First turn on the lamp, then pull out the drawer. Finally, reach the cube!",
           "Please switch on the lamp. After that, open the drawer; next, reach the block",
           "Could you open the drawer after turning on the light, and then go to the blue cube?",
           "Before opening the drawer, switch on the light, then reach the block",
           "OPEN THE LIGHT THEN OPEN THE DRAWER THEN REACH THE BLUE BLOCK",
           "open light then open drawer then reach blue block",
           "turn on the light before pulling out the drawer and finally touch the cube",
       }) {
    INFO(phrasing);
    CHECK(stage_names(decompose(s, phrasing)) == canonical);
  }
  CHECK(stage_names(decompose(s, "put the blue cube into the drawer after opening the drawer")) ==
        std::vector<std::string>{"open the drawer", "move the blue block to the drawer"});
  CHECK(stage_names(decompose(s, "open the drawer then open the box then move the block onto the table",
                              [&] {
                                auto st = s->default_states();
                                st[s->object_index("blue_block")] = 0;  // in the drawer
                                return st;
                              }())) ==
        std::vector<std::string>{"open the drawer", "open the box", "move the blue block to the table"});
}

TEST_CASE("the decomposer refuses what it cannot parse or must not plan", "[decomposer][errors]") {
  CHECK_THAT(error_of("open the drawer then dance a jig"),
             Contains("cannot parse \"dance a jig\"") && Contains("closest stages"));
  CHECK_THAT(error_of("opne the drawr"), Contains("\"open the drawer\""));
  CHECK_THAT(error_of(""), Contains("no step found"));
  CHECK_THAT(error_of("   ,,, then "), Contains("no step found"));
  CHECK_THAT(error_of(std::string(100 * 1024, 'a')), Contains("102400 bytes") && Contains("at most 4096"));
  CHECK_THAT(error_of("open the dr\xFF" "awer"), Contains("invalid UTF-8 at byte 11"));
  CHECK_THAT(error_of("open the caf\xC3\xA9 door"), Contains("cannot parse"));
  // Placing into a closed drawer that no earlier stage opens.
  CHECK_THAT(error_of("move the blue block to the drawer"),
             Contains("stage 0 \"move the blue block to the drawer\"") && Contains("The drawer is open"));
  CHECK_THAT(error_of("open the drawer then open the drawer"), Contains("adjacent stages"));
  CHECK_THAT(error_of("close the drawer"), Contains("precondition"));
  CHECK_THROWS_AS(decompose(schemas::paper_sim(), "open the box then close the box"), schema_error);
}
