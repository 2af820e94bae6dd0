// Tests for the escape probe (escape_probe.hpp): TaskEnv keeps each environment's last episode and a replay of it
// gives the potentials the environment gave; the experts carry on to the goal from any motion's start, and not
// from where no script starts; the probe's rises are the oracle's own when the oracle is the reward, and the
// success alone under the sparse reward, and a wall is found where the reward falls; the same along expert
// demonstrations from the task's start (probe_experts).
#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <vector>

#include "escape_probe.hpp"
#include "rewards/zoo.hpp"

namespace rl = victor::rl;
namespace tw = victor::toyworld;

namespace {

// The worlds of `task`'s expert video up to and including frame `last`.
std::vector<tw::World> prefix(int task, std::uint64_t seed, std::size_t last) {
  const auto frames = tw::run_task(task, seed).frames;
  REQUIRE(last < frames.size());
  return {frames.begin(), frames.begin() + std::ptrdiff_t(last) + 1};
}

// The frames of `task`'s expert video where a motion starts (its label changes), the first excepted.
std::vector<std::size_t> motion_starts(int task, std::uint64_t seed) {
  const tw::Rollout r = tw::run_task(task, seed);
  std::vector<std::size_t> at;
  for (std::size_t t = 2; t < r.frames.size(); ++t)
    if (r.motion[t] != r.motion[t - 1]) at.push_back(t - 1);
  return at;
}

// phi = 0.5 up to world `stop` of the episode, 0.2 at the next and 0.6 after: a wall of 0.3 at the first step on.
// Every step reads motion `read`. Every environment of a batch alike, the episodes started together.
struct WallReward final : rl::RewardFunction {
  WallReward(std::size_t stop, std::optional<victor::MotionId> read = std::nullopt) : stop(stop), read(read) {}
  bool needs_frames() const override { return false; }
  void begin(std::size_t) override {}
  void reset(std::size_t, const victor::Observation&) override { t = 0; }
  void step(std::span<const victor::Observation>, std::span<float> reward, std::span<float> potential) override {
    ++t;
    std::fill(reward.begin(), reward.end(), 0.f);
    std::fill(potential.begin(), potential.end(), t <= stop ? 0.5f : t == stop + 1 ? 0.2f : 0.6f);
  }
  std::optional<victor::MotionId> motion_read(std::size_t) const override { return read; }
  std::size_t stop, t = 0;
  std::optional<victor::MotionId> read;
};

}  // namespace

TEST_CASE("TaskEnv keeps each environment's last episode, and replaying it gives the potentials it gave", "[escape]") {
  rl::ZooSettings s;  // a victor MPE trained in moments: its potential reads frames and carries motion history
  s.per_motion = 4;
  s.arbitrary = 4;
  s.mpe.train.steps = 5;
  s.mpe.progress_bar = false;
  const rl::RewardZoo zoo(s, {"victor"}, nullptr);
  const int task = tw::task_index("open the drawer then open the light");
  constexpr int horizon = 12;
  rl::TaskEnvConfig config{.task = task, .envs = 3, .horizon = horizon, .frame = zoo.frame(), .seed = 5};

  rl::TaskEnv plain(config, zoo.make("victor", task));
  CHECK(plain.last_episode(0).empty());  // kept only when asked for

  config.keep_episodes = true;
  rl::TaskEnv env(config, zoo.make("victor", task));
  victor::nn::Mat<float> obs;
  env.reset(obs);
  std::vector<tw::World> starts;
  for (std::size_t i = 0; i < env.size(); ++i) starts.push_back(env.world(i));
  CHECK(env.last_episode(0).empty());  // none has finished
  std::vector<std::vector<float>> given(env.size());
  rl::VecStep step;
  tw::Rng rng(17);
  for (int t = 0; t < horizon; ++t) {
    std::vector<int> actions(env.size());
    for (auto& a : actions) a = int(rng.next() % std::uint64_t(env.actions()));
    env.step(actions, step);
    for (std::size_t i = 0; i < env.size(); ++i) given[i].push_back(env.potentials()[i]);
  }
  std::vector<std::vector<tw::World>> episodes;
  for (std::size_t i = 0; i < env.size(); ++i) {
    INFO("environment " << i);
    REQUIRE(step.truncated[i]);  // 12 random steps do not open a drawer and the light
    const auto& e = env.last_episode(i);
    REQUIRE(e.size() == horizon + 1);
    CHECK(e.front().gripper().x == starts[i].gripper().x);
    CHECK(e.front().gripper().y == starts[i].gripper().y);
    CHECK(env.world(i).gripper().x != starts[i].gripper().x);  // the environment has started again
    episodes.push_back(e);
  }
  const auto replayed = rl::replay_potentials(*zoo.make("victor", task), episodes, task, zoo.frame());
  for (std::size_t i = 0; i < env.size(); ++i) {
    REQUIRE(replayed[i].size() == given[i].size());
    for (std::size_t t = 0; t < given[i].size(); ++t) CHECK(replayed[i][t] == Approx(given[i][t]).margin(1e-6));
  }
  // A shorter video in the batch keeps its own length; an empty one is refused.
  episodes[1].resize(5);
  CHECK(rl::replay_potentials(*zoo.make("victor", task), episodes, task, zoo.frame())[1].size() == 4);
  episodes[2].clear();
  CHECK_THROWS_WITH(rl::replay_potentials(*zoo.make("victor", task), episodes, task, zoo.frame()),
                    Catch::Contains("a video has no world"));
}

TEST_CASE("the experts carry on to the goal from where any motion of a task starts", "[escape]") {
  for (int task = 0; task < tw::task_count; ++task) {
    const auto starts = motion_starts(task, 8);
    for (std::size_t at : starts) {
      INFO(tw::task_names[std::size_t(task)] << ", from frame " << at);
      const auto way = rl::expert_continuation(task, prefix(task, 8, at).back(), 21);
      REQUIRE(way);
      CHECK(tw::task_success(task, way->frames.back()));
      CHECK(way->frames.size() > 1);
    }
  }
  const int pick = tw::task_index("pick the blue block");
  const tw::Rollout demo = tw::run_task(pick, 8);
  CHECK_FALSE(rl::expert_continuation(pick, demo.frames.back(), 21));  // done: nowhere to go
  // Holding the block part-lifted is the start of no expert script.
  const auto lifting = std::find_if(demo.frames.begin(), demo.frames.end(), [](const tw::World& w) {
    return w.holding() && w.block().z > tw::geom::block_half + 0.01 && w.block().z < tw::geom::picked_height - 0.01;
  });
  REQUIRE(lifting != demo.frames.end());
  CHECK_FALSE(rl::expert_continuation(pick, *lifting, 21));
}

TEST_CASE("the probe's rises are the oracle's own under the oracle, and the success alone under sparse", "[escape]") {
  const rl::RewardZoo zoo(rl::ZooSettings{}, {"victor-oracle"}, nullptr);
  const int task = tw::task_index("open the drawer then open the light");
  const auto starts = motion_starts(task, 4);
  REQUIRE(starts.size() == 2);  // pull the drawer, push the button
  std::vector<std::vector<tw::World>> episodes;
  for (std::size_t at : starts) episodes.push_back(prefix(task, 4, at));
  episodes.push_back(tw::run_task(task, 4).frames);  // a success, which is not probed
  const auto oracle = zoo.make("victor-oracle", task);

  const rl::EscapeProbe same = rl::probe_escape(task, episodes, *zoo.make("victor-oracle", task), *oracle, {32}, 1);
  CHECK(same.stopped == int(starts.size()));
  CHECK(same.continued == same.stopped);
  CHECK(std::accumulate(same.stops.begin(), same.stops.end(), 0) == same.stopped);
  long steps = 0;
  double rise = 0;
  for (const auto& m : same.motions) {
    CHECK(m.reward == m.oracle);
    CHECK(m.against == 0);
    steps += m.steps, rise += m.oracle;
  }
  CHECK(steps > 0);
  CHECK(rise > 0);
  CHECK(rise < double(same.continued));  // from phi(stop) >= 0 to the goal's 1, each

  // The oracle reads at every step the motion its annotation places the world in, until the task is done.
  std::vector<std::vector<std::optional<victor::MotionId>>> reads;
  const tw::SchemaMap schema(*victor::schemas::paper_sim());
  const auto phi = rl::replay_potentials(*oracle, episodes, task, {32}, &reads);
  REQUIRE(reads.size() == episodes.size());
  for (std::size_t v = 0; v < episodes.size(); ++v) {
    REQUIRE(reads[v].size() == phi[v].size());
    for (std::size_t t = 1; t < episodes[v].size(); ++t) {
      INFO("video " << v << ", world " << t);
      const auto there = tw::task_motion_at(task, episodes[v][t]);
      REQUIRE(bool(reads[v][t - 1]) == bool(there));
      if (there) CHECK(schema.toy_motion(*reads[v][t - 1]) == there->first);
    }
  }
  CHECK_FALSE(rl::SparseReward().motion_read(0));  // it reads no motion

  const rl::EscapeProbe sparse = rl::probe_escape(task, episodes, *zoo.make("sparse", task), *oracle, {32}, 1);
  double success = 0;
  for (const auto& m : sparse.motions) success += m.reward;
  CHECK(success == Approx(sparse.continued));  // 0 until the goal, then 1
  CHECK(sparse.motions[int(tw::Motion::push_button)].reward == Approx(sparse.continued));  // the last motion
  for (std::size_t m = 0; m < same.motions.size(); ++m) CHECK(sparse.motions[m].oracle == same.motions[m].oracle);

  for (const auto& m : sparse.motions) CHECK(m.walls == 0);  // it never falls

  // A fall of 0.3 below the potential at the stop is one wall, at the motion of the experts' first step.
  const std::vector<std::vector<tw::World>> one{episodes.front()};
  WallReward walled(one.front().size() - 1);
  const rl::EscapeProbe w = rl::probe_escape(task, one, walled, *oracle, {32}, 1);
  REQUIRE(w.continued == 1);
  int walls = 0;
  double height = 0;
  for (const auto& m : w.motions) {
    walls += m.walls, height += m.wall_height;
    if (m.walls) CHECK(m.steps > 0);
  }
  CHECK(walls == 1);
  CHECK(height == Approx(0.3).margin(1e-6));
  for (const auto& m : w.motions) CHECK(m.top_misread + std::accumulate(m.top_read.begin(), m.top_read.end(), 0) == 0);
  // The top of that wall is the stop. A reward that reads the oracle's motion there reads it right; one that reads
  // another motion misreads it.
  const tw::Motion stop_motion = tw::task_motion_at(task, one.front().back())->first;
  const tw::Motion other = stop_motion == tw::Motion::lift_block ? tw::Motion::reach_block : tw::Motion::lift_block;
  for (const tw::Motion read : {stop_motion, other}) {
    INFO(tw::description(read));
    WallReward reading(one.front().size() - 1, schema.motion(read));
    const rl::EscapeProbe r = rl::probe_escape(task, one, reading, *oracle, {32}, 1);
    REQUIRE(rl::most_walled(r));
    const rl::MotionRise& m = r.motions[std::size_t(*rl::most_walled(r))];
    CHECK(m.top_read[std::size_t(read)] == 1);
    CHECK(std::accumulate(m.top_read.begin(), m.top_read.end(), 0) == 1);
    CHECK(m.top_misread == (read == stop_motion ? 0 : 1));
    rl::EscapeProbe sum = r;
    sum += r;
    CHECK(sum.motions[std::size_t(*rl::most_walled(r))].top_read[std::size_t(read)] == 2);
  }
  CHECK(rl::wall_count(w) == 1);
  REQUIRE(rl::most_walled(w));
  CHECK(w.motions[std::size_t(*rl::most_walled(w))].walls == 1);
  CHECK_FALSE(rl::most_walled(sparse));
  rl::EscapeProbe two = w;
  two.motions[int(tw::Motion::push_button)].walls = 2;
  CHECK(rl::most_walled(two) == tw::Motion::push_button);
  CHECK(rl::wall_count(two) == 3);

  episodes.push_back({episodes.front().front()});
  CHECK_THROWS_WITH(rl::probe_escape(task, episodes, *oracle, *oracle, {32}, 1),
                    Catch::Contains("episode " + std::to_string(episodes.size() - 1) + " has 1 worlds"));
}

TEST_CASE("probe_experts measures the reward along whole expert demonstrations from the task's starts", "[escape]") {
  const rl::RewardZoo zoo(rl::ZooSettings{}, {"victor-oracle"}, nullptr);
  const int task = tw::task_index("open the drawer then open the light");
  const auto oracle = zoo.make("victor-oracle", task);
  constexpr int n = 5;

  // Under the oracle: every demonstration starts in the task's first motion and reaches the goal, the potential
  // never falls, and the rises add up to the way from the start's potential (at least 0) to the goal's 1.
  const rl::EscapeProbe same = rl::probe_experts(task, n, *zoo.make("victor-oracle", task), *oracle, {32}, 3);
  CHECK(same.stopped == n);
  CHECK(same.continued == n);
  CHECK(same.stops[int(tw::task(task).stages.front().motions.front())] == n);
  CHECK(rl::wall_count(same) == 0);
  double rise = 0;
  long steps = 0;
  for (const auto& m : same.motions) {
    CHECK(m.reward == m.oracle);
    rise += m.oracle, steps += m.steps;
  }
  CHECK(rise > 0.9 * n);  // the oracle starts near 0
  CHECK(rise <= n + 1e-6);
  // Every motion of the task is stepped through, along each demonstration.
  for (const auto& stage : tw::task(task).stages)
    for (const tw::Motion m : stage.motions) CHECK(same.motions[std::size_t(m)].steps >= n);
  CHECK(steps == same.motions[int(tw::Motion::reach_closed_drawer_holder)].steps +
                     same.motions[int(tw::Motion::pull_drawer)].steps +
                     same.motions[int(tw::Motion::push_button)].steps);

  // The same seed, the same demonstrations; another seed, other starts.
  const rl::EscapeProbe again = rl::probe_experts(task, n, *oracle, *oracle, {32}, 3);
  const rl::EscapeProbe other = rl::probe_experts(task, n, *oracle, *oracle, {32}, 4);
  CHECK(again.motions[int(tw::Motion::pull_drawer)].steps == same.motions[int(tw::Motion::pull_drawer)].steps);
  CHECK(again.motions[int(tw::Motion::pull_drawer)].oracle == same.motions[int(tw::Motion::pull_drawer)].oracle);
  CHECK(other.motions[int(tw::Motion::reach_closed_drawer_holder)].oracle !=
        same.motions[int(tw::Motion::reach_closed_drawer_holder)].oracle);

  // A reward that falls by 0.3 at the experts' first step sets one wall in each demonstration's way, at the task's
  // first motion.
  WallReward walled(1);
  const rl::EscapeProbe w = rl::probe_experts(task, n, walled, *oracle, {32}, 3);
  CHECK(rl::wall_count(w) == n);
  CHECK(rl::most_walled(w) == tw::task(task).stages.front().motions.front());
  double height = 0;
  for (const auto& m : w.motions) height += m.wall_height;
  CHECK(height == Approx(0.3 * n).margin(1e-5));

  CHECK(rl::probe_experts(task, 0, *oracle, *oracle, {32}, 3).stopped == 0);
  CHECK_THROWS_WITH(rl::probe_experts(task, -1, *oracle, *oracle, {32}, 3),
                    Catch::Contains("-1 demonstrations, expected 0 or more"));
}
