// The victor-task command: output, exit codes (0 ok, 1 bad input, 2 bad usage) and messages.
#include <catch2/catch.hpp>

#include <victor/knowledge.hpp>

#include "support/command.hpp"

using victor::test::run_command;
using Catch::Matchers::Contains;

namespace {
victor::test::CommandResult task(std::vector<std::string> args, const std::string& input = "") {
  return run_command(VICTOR_TASK_CLI, args, input);
}
}  // namespace

TEST_CASE("victor-task decompose prints canonical knowledge that validate accepts", "[cli]") {
  const auto r = task({"decompose", "--initial", "blue_block=The blue block is in the drawer", "--",
                       "open the drawer then open the box then move the blue block to the table"});
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["interact_objects"] == nlohmann::json{"drawer", "box", "blue_block"});
  CHECK(j["stages"].size() == 3);
  CHECK(j["stages"][0]["environment"]["blue_block"] == "The blue block is in the drawer");
  CHECK(j["goal_environment"]["blue_block"] == "The blue block is on the table");
  const auto v = task({"validate", "-"}, r.out);
  CHECK(v.exit_code == 0);
  CHECK(v.out == r.out);
  const auto x = task({"decompose", "--schema", "xskill", "open the light then close the drawer"});
  CHECK(x.exit_code == 0);
  CHECK_THAT(x.out, Contains("push the drawer so that it is closed"));
}

TEST_CASE("victor-task prompt renders the appendix prompt with the initial states", "[cli]") {
  const auto r = task({"prompt", "--initial", "drawer=The drawer is open", "pick the blue block"});
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("You are a task splitter") && Contains("### box (slide forward to open") &&
                        Contains("Task: pick the blue block\nInitial environment:\n- drawer: \"The drawer is open\""));
}

TEST_CASE("victor-task demo scores an oracle episode", "[cli]") {
  const auto r = task({"demo"});
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("pull the drawer out") && Contains("(goal reached)") && Contains("216.00"));
}

TEST_CASE("victor-task exit codes: 2 for usage, 1 for bad input", "[cli][errors]") {
  CHECK(task({}).exit_code == 2);
  CHECK(task({"frobnicate"}).exit_code == 2);
  CHECK(task({"decompose"}).exit_code == 2);
  CHECK(task({"decompose", "--schema"}).exit_code == 2);
  CHECK(task({"decompose", "--bogus", "x"}).exit_code == 2);
  CHECK(task({"decompose", "--initial", "drawer", "open the box"}).exit_code == 2);
  const auto bad_state = task({"decompose", "--initial", "drawer=ajar", "open the box"});
  CHECK(bad_state.exit_code == 1);
  CHECK_THAT(bad_state.err, Contains("unknown state \"ajar\"") && Contains("The drawer is open"));
  const auto unparsed = task({"decompose", "open the fridge"});
  CHECK(unparsed.exit_code == 1);
  CHECK_THAT(unparsed.err, Contains("cannot parse \"open the fridge\""));
  CHECK(task({"decompose", "--", "--looks-like-an-option"}).exit_code == 1);
  CHECK(task({"validate", "/nonexistent/answer.json"}).exit_code == 1);
  const auto garbage = task({"validate", "-"}, "{\"stages\": [{\"interacted_object\": \"fridge\"}]}");
  CHECK(garbage.exit_code == 1);
  CHECK_THAT(garbage.err, Contains("stages[0].interacted_object") && Contains("fridge"));
  CHECK(task({"validate", "-"}, "\x01\x02 not json").exit_code == 1);
  CHECK(task({"decompose", "--schema", "/nonexistent/schema.json", "open the box"}).exit_code == 1);
}
