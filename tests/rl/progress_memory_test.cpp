// Tests for the memory of progress (progress_memory.hpp): over a stand-in learned evaluator that reads what a
// script says, a held memory keeps the furthest progress of one stage and motion*, the moving average blends, and
// either starts afresh at a reset, a stage change, a change of motion* and a batch of another size.
#include <catch2/catch.hpp>

#include <span>
#include <vector>

#include "rewards/progress_memory.hpp"

namespace rl = victor::rl;
using victor::MotionEstimate;
using victor::Observation;
using victor::StageIndex;

namespace {

// A learned evaluator that gives observation i the script's estimate i of the call; it counts its resets.
struct Scripted {
  struct task_type {};
  struct workspace_type {
    std::vector<MotionEstimate> next;
    std::vector<std::size_t> resets;
  };

  task_type prepare(const victor::TaskKnowledge&) const { return {}; }
  workspace_type make_workspace(const task_type&, std::size_t) const { return {}; }
  void reset(workspace_type& ws, std::size_t i) const { ws.resets.push_back(i); }
  void evaluate(const task_type&, std::span<const Observation> obs, std::span<const StageIndex>,
                std::span<MotionEstimate> out, workspace_type& ws) const {
    REQUIRE(ws.next.size() == obs.size());
    for (std::size_t i = 0; i < obs.size(); ++i) out[i] = ws.next[i];
  }
};

using Memory = rl::RememberedProgressEvaluator<Scripted>;

// Reads one batch: observation i at stages[i] with the learned estimate learned[i]; returns the progress given.
std::vector<float> read(const Memory& memory, Memory::workspace_type& ws, std::vector<StageIndex> stages,
                        std::vector<MotionEstimate> learned) {
  ws.learned.next = learned;
  const std::vector<Observation> obs(learned.size());
  std::vector<MotionEstimate> out(learned.size());
  memory.evaluate({}, obs, stages, out, ws);
  std::vector<float> progress;
  for (std::size_t i = 0; i < out.size(); ++i) {
    CHECK(out[i].motion == learned[i].motion);  // the memory leaves motion* and confidence as read
    CHECK(out[i].confidence == learned[i].confidence);
    progress.push_back(out[i].progress);
  }
  return progress;
}

}  // namespace

TEST_CASE("ProgressMemory holds the furthest reading or blends it, and refuses a memory outside its range",
          "[progress-memory]") {
  CHECK(rl::ProgressMemory{.held = true}(0.6f, 0.4f) == 0.6f);
  CHECK(rl::ProgressMemory{.held = true}(0.4f, 0.6f) == 0.6f);
  CHECK(rl::ProgressMemory{.ema = 0.75f}(0.8f, 0.4f) == Approx(0.7f));
  CHECK(rl::ProgressMemory{.ema = 0.75f}.active());
  CHECK_FALSE(rl::ProgressMemory{}.active());
  CHECK_THROWS_WITH(rl::ProgressMemory{.ema = 1}.check(), "ProgressMemory: ema must lie in [0, 1), got 1.000000");
  CHECK_THROWS_WITH(rl::ProgressMemory{.ema = -0.5f}.check(), Catch::Contains("got -0.5"));
  CHECK_THROWS_WITH(Memory(Scripted{}, {.ema = 0.5f, .held = true}),
                    "ProgressMemory: held and ema are two memories; give one");
}

TEST_CASE("a held memory keeps the furthest progress of one stage and motion*, per environment",
          "[progress-memory]") {
  const Memory memory(Scripted{}, {.held = true});
  auto ws = memory.make_workspace({}, 2);
  // Environment 0 falls back in motion 1 and is held; environment 1 rises and reads as it goes.
  CHECK(read(memory, ws, {0, 0}, {{1, 0.5f, 0.9f}, {0, 0.1f, 0.9f}}) == std::vector<float>{0.5f, 0.1f});
  CHECK(read(memory, ws, {0, 0}, {{1, 0.3f, 0.8f}, {0, 0.2f, 0.9f}}) == std::vector<float>{0.5f, 0.2f});
  CHECK(read(memory, ws, {0, 0}, {{1, 0.6f, 0.8f}, {0, 0.1f, 0.9f}}) == std::vector<float>{0.6f, 0.2f});
  // motion* changes (env 0), the stage changes (env 1): each reads afresh.
  CHECK(read(memory, ws, {0, 1}, {{2, 0.1f, 0.9f}, {0, 0.05f, 0.9f}}) == std::vector<float>{0.1f, 0.05f});
  // Back at motion 1, environment 0 has forgotten its 0.6.
  CHECK(read(memory, ws, {0, 1}, {{1, 0.2f, 0.9f}, {0, 0.0f, 0.9f}}) == std::vector<float>{0.2f, 0.05f});
  // A reset forgets one environment, and resets the learned evaluator's memory of it too.
  memory.reset(ws, 1);
  CHECK(ws.learned.resets == std::vector<std::size_t>{1});
  CHECK(read(memory, ws, {0, 1}, {{1, 0.1f, 0.9f}, {0, 0.0f, 0.9f}}) == std::vector<float>{0.2f, 0.0f});
  // A batch of another size starts with no memory.
  CHECK(read(memory, ws, {0}, {{1, 0.1f, 0.9f}}) == std::vector<float>{0.1f});
}

TEST_CASE("a moving-average memory blends the readings of one motion* and restarts at a new one",
          "[progress-memory]") {
  const Memory memory(Scripted{}, {.ema = 0.5f});
  auto ws = memory.make_workspace({}, 1);
  CHECK(read(memory, ws, {0}, {{0, 0.2f, 1}}) == std::vector<float>{0.2f});
  CHECK(read(memory, ws, {0}, {{0, 0.6f, 1}})[0] == Approx(0.4f));
  CHECK(read(memory, ws, {0}, {{0, 0.2f, 1}})[0] == Approx(0.3f));
  CHECK(read(memory, ws, {0}, {{1, 0.9f, 1}}) == std::vector<float>{0.9f});
}
