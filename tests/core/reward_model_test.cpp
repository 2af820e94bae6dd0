// The RewardModel host: shaping, properties along oracle episodes, misordered episodes, batches,
// threads, wrappers, bad values, and no heap allocation per step after begin.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <thread>
#include <type_traits>
#include <vector>

#include <victor/victor.hpp>

#include "common/oracle_episode.hpp"
#include "support/paper_tasks.hpp"

using namespace victor;

// Counts heap allocations of the calling thread while `counting` is set.
namespace {
thread_local bool counting = false;
thread_local long allocations = 0;
}  // namespace

void* operator new(std::size_t n) {
  if (counting) ++allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return std::malloc(n ? n : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

std::vector<StepInfo> run(const OracleVictor& model, const TaskKnowledge& k,
                          const std::vector<examples::OracleFrame>& frames) {
  auto episode = model.begin(k);
  std::vector<StepInfo> out;
  for (const auto& o : examples::observations(frames)) out.push_back(model.step(episode, o));
  return out;
}

// An evaluator whose embeddings went bad.
struct NanEvaluator : OracleMotionEvaluator {
  void evaluate(const task_type&, std::span<const Observation>, std::span<const StageIndex>,
                std::span<MotionEstimate> out, workspace_type&) const {
    for (auto& m : out) m = MotionEstimate{0, std::nanf(""), 1};
  }
};

}  // namespace

TEST_CASE("along an oracle episode phi never decreases and ends at its maximum", "[reward][property]") {
  const OracleVictor model;
  const auto s = schemas::paper_sim();
  for (const auto& task : test::paper_tasks) {
    INFO(task.instruction);
    const auto k = decompose(s, task.instruction, test::initial_states(*s, task));
    const auto frames = examples::oracle_episode(k, 5);
    const auto steps = run(model, k, frames);
    CHECK(steps.front().reward == 0.0f);
    float total = 0;
    for (std::size_t t = 1; t < steps.size(); ++t) {
      CHECK(steps[t].potential >= steps[t - 1].potential);
      CHECK(steps[t].reward == Approx(steps[t].potential - steps[t - 1].potential));
      total += steps[t].reward;
    }
    CHECK(steps.back().potential == Approx(Hierarchical{}.maximum(k)));
    CHECK(total == Approx(steps.back().potential - steps.front().potential));  // shaping telescopes
    CHECK(steps.back().success);
    for (std::size_t t = 0; t + 1 < steps.size(); ++t) CHECK_FALSE(steps[t].success);
  }
}

TEST_CASE("a misordered episode does not advance the stage (Appendix B.1)", "[reward][property]") {
  // The paper's case: a "reach the blue block" video scored under a three-stage instruction.
  const auto s = schemas::paper_sim();
  const auto k = decompose(s, "open the light then open the drawer then reach the blue block");
  const auto reach_only = decompose(s, "reach the blue block");
  auto frames = examples::oracle_episode(reach_only, 6);
  frames.back().success = false;  // the long task's success predicate does not hold
  const auto steps = run(OracleVictor{}, k, frames);
  for (const auto& info : steps) {
    CHECK(info.stage == 0);
    CHECK(info.potential == 0.0f);  // reaching is no candidate of the light stage: no progress
    CHECK_FALSE(info.success);
  }
}

TEST_CASE("the environment's success signal counts as reaching the goal", "[reward]") {
  const auto k = decompose(schemas::paper_sim(), "reach the blue block");
  const WithSuccessBonus<RewardModel<GroundTruthStates, ExactMatch, OracleMotionEvaluator, Sparse>> model{
      {}, SuccessBonus{10.0f}};
  auto e = model.begin(k);
  ObjectStates st = k.stages[0].environment;
  Observation o;
  o.states = &st;
  CHECK(model.step(e, o).reward == 0.0f);
  o.task_success = true;
  const StepInfo done = model.step(e, o);
  CHECK(done.success);
  CHECK(done.potential == 1.0f);
  CHECK(done.reward == Approx(1.0f + 10.0f));
}

TEST_CASE("gamma shapes as gamma * phi_t - phi_{t-1}", "[reward]") {
  const auto k = decompose(schemas::paper_sim(), "open the drawer");
  const OracleVictor model({}, {}, {}, {}, 0.5f);
  const auto frames = examples::oracle_episode(k, 2);
  auto e = model.begin(k);
  const auto obs = examples::observations(frames);
  const StepInfo a = model.step(e, obs[0]), b = model.step(e, obs[1]);
  CHECK(b.reward == Approx(0.5f * b.potential - a.potential));
  model.reset(e, 0);
  CHECK(model.step(e, obs[1]).reward == 0.0f);  // a new episode starts from its own phi(o_0)
}

TEST_CASE("a batch gives the same results as single episodes, and threads can share one model", "[reward]") {
  const OracleVictor model;
  const auto k = decompose(schemas::paper_sim(), "open the box then open the light then pick the blue block");
  const auto task = model.prepare(k);
  const auto frames = examples::oracle_episode(k, 3);
  const auto obs = examples::observations(frames);
  const auto expected = run(model, k, frames);
  // Batch: environment i is i frames ahead.
  const std::size_t n = 4;
  auto batch = model.begin_batch(task, n);
  std::vector<Observation> step_obs(n);
  std::vector<StepInfo> out(n);
  for (std::size_t t = 0; t + n <= obs.size(); ++t) {
    for (std::size_t i = 0; i < n; ++i) step_obs[i] = obs[t + i];
    model.step(batch, step_obs, out);
    CHECK(out[0].potential == expected[t].potential);
    CHECK(out[n - 1].potential == expected[t + n - 1].potential);
  }
  std::vector<std::thread> threads;
  std::atomic<int> mismatches{0};
  for (int th = 0; th < 4; ++th)
    threads.emplace_back([&] {
      for (int rep = 0; rep < 50; ++rep) {
        auto e = model.begin(task);
        for (std::size_t t = 0; t < obs.size(); ++t)
          if (model.step(e, obs[t]).potential != expected[t].potential) ++mismatches;
      }
    });
  for (auto& t : threads) t.join();
  CHECK(mismatches == 0);
  std::vector<StepInfo> too_small(n - 1);
  CHECK_THROWS_AS(model.step(batch, step_obs, too_small), shape_error);
}

TEST_CASE("NaN from an evaluator is refused with a clear error", "[reward][errors]") {
  const RewardModel<GroundTruthStates, ExactMatch, NanEvaluator, Hierarchical> model;
  const auto k = decompose(schemas::paper_sim(), "open the drawer");
  auto e = model.begin(k);
  ObjectStates st = k.stages[0].environment;
  Observation o;
  o.states = &st;
  CHECK_THROWS_WITH(model.step(e, o), Catch::Matchers::Contains("environment 0 gave a non-finite value"));
  TaskKnowledge empty = k;
  empty.stages.clear();
  CHECK_THROWS_AS(model.prepare(empty), schema_error);
}

TEST_CASE("reward normalisation divides by the running std of discounted returns", "[reward]") {
  const auto k = decompose(schemas::paper_sim(), "open the drawer");
  const Normalized<OracleVictor> model({}, RewardNormalization{0.9f});
  auto e = model.begin(k);
  const auto frames = examples::oracle_episode(k, 4);
  const auto obs = examples::observations(frames);
  const OracleVictor raw;
  auto r = raw.begin(k);
  RunningMeanStd stats;
  double ret = 0;
  for (const auto& o : obs) {
    const float raw_reward = raw.step(r, o).reward;
    ret = ret * 0.9 + raw_reward;
    const double x[] = {ret};
    stats.update(x);
    CHECK(model.step(e, o).reward == Approx(raw_reward / std::sqrt(stats.var + 1e-8)));
  }
  model.reset(e, 0);  // the statistics survive a reset; the running return does not
  CHECK(e.transform.stats.count > 1.0);
  CHECK(e.transform.returns[0] == 0.0);
}

// A caller (e.g. an environment deciding whether to annotate motions) can see a model's evaluator through wrappers.
static_assert(std::is_same_v<Normalized<WithSuccessBonus<OracleVictor>>::evaluator_type, OracleMotionEvaluator>);

TEST_CASE("no heap allocation per step after begin, for 1 and 256 environments", "[reward][allocation]") {
  const Normalized<WithSuccessBonus<OracleVictor>> model;
  const auto k = decompose(schemas::paper_sim(), "open the drawer then move the blue block to the drawer");
  const auto frames = examples::oracle_episode(k, 4);
  const auto obs = examples::observations(frames);
  for (std::size_t n : {std::size_t(1), std::size_t(256)}) {
    auto batch = model.begin_batch(model.prepare(k), n);
    std::vector<Observation> step_obs(n);
    std::vector<StepInfo> out(n);
    allocations = 0;
    counting = true;
    for (std::size_t t = 0; t < obs.size(); ++t) {
      for (std::size_t i = 0; i < n; ++i) step_obs[i] = obs[(t + i) % obs.size()];
      model.step(batch, step_obs, out);
      if (t % 5 == 0) model.reset(batch, t % n);
    }
    counting = false;
    INFO(n << " environments");
    CHECK(allocations == 0);
  }
  // The counter itself works: a vector allocates.
  counting = true;
  allocations = 0;
  std::vector<int> v(10);
  counting = false;
  CHECK(allocations == 1);
}

namespace {
// Ground truth with per-environment memory to forget, like ClassifierStates' hold rule; it logs its resets.
struct RememberingStates : GroundTruthStates {
  std::shared_ptr<std::vector<std::size_t>> resets = std::make_shared<std::vector<std::size_t>>();
  void reset(workspace_type&, std::size_t i) const { resets->push_back(i); }
};
}  // namespace

TEST_CASE("reset restarts the state estimator's memory of that environment only", "[reward]") {
  const auto k = decompose(schemas::paper_sim(), "open the drawer");
  const RewardModel<RememberingStates, ExactMatch, OracleMotionEvaluator, Hierarchical> model;
  auto batch = model.begin_batch(model.prepare(k), 3);
  model.reset(batch, 1);
  CHECK(*model.state_estimator().resets == std::vector<std::size_t>{1});
}
