// Scripted closed-loop experts with noise for the 15 motions, their composition into tasks,
// "arbitrary movement" episodes (the negatives of the motion-contrastive loss, §4.3) and misordered
// videos (Appendix B.1). Rollouts are world snapshots with per-frame motion labels; render them later.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "tasks.hpp"
#include "world.hpp"

namespace victor::toyworld {

// A motion can start from this world (its precondition), and it has reached its goal.
bool can_start(Motion m, const World& w);
bool motion_done(Motion m, const World& start, const World& now);

// Object states from which motion `m` can start once the gripper is placed (drawn at random), and a
// random valid start of `m`: random states, then the predecessor motions run by their experts
// (e.g. "pull the drawer out" starts where "reach the closed drawer holder top" ended).
WorldStates random_states_for(Motion m, Rng& rng);
World random_start(Motion m, std::uint64_t seed);
// A valid start of `m` where another object's stage has just ended, as when a motion is clipped from a long
// demonstration: random states, a random stage-ending motion of another object (e.g. "pull the drawer out")
// run by its experts after its predecessors, then m's predecessors. "reach the blue block" then begins with
// the gripper at the drawer handle it has just pulled.
World handover_start(Motion m, std::uint64_t seed);

struct ExpertNoise {
  double speed_lo = 0.03, speed_hi = 0.04;  // per-axis speed per step, drawn per episode
  double sigma = 0.006;                     // Gaussian jitter per axis, faded out near each target
};

class MotionExpert {
 public:
  MotionExpert(Motion m, std::uint64_t seed, ExpertNoise noise = {});
  Motion motion() const { return motion_; }
  // The next command, or nullopt once the expert's script is finished.
  std::optional<Command> next(const World& w);

 private:
  std::optional<Command> approach(const World& w, Vec3 target, double tolerance, bool move_y = true);
  Motion motion_;
  Rng rng_;
  ExpertNoise noise_;
  double speed_;
  int phase_ = 0;
  Vec3 goal_;  // a target fixed when its phase starts (table spot, lift point, retreat point)
  bool goal_set_ = false;
};

// frames[0] is the start; frames[t] the world after t commands. motion[t] is the motion whose command
// produced frame t (frame 0: the first motion), -1 for arbitrary movement; progress[t] is the
// fraction of that motion done, in [0, 1] (0 for arbitrary movement).
struct Rollout {
  std::vector<World> frames;
  std::vector<int> motion;
  std::vector<float> progress;
  bool success = false;  // every motion started and reached its goal (tasks: the task succeeded)
};

inline constexpr int max_motion_steps = 80;

// Runs the experts of `motions` one after another from `start`; stops at the first that cannot start
// or does not finish.
Rollout run_motions(const World& start, std::span<const Motion> motions, std::uint64_t seed, ExpertNoise noise = {});
Rollout run_motion(const World& start, Motion m, std::uint64_t seed, ExpertNoise noise = {});
// Resets to the task's initial states (positions from `seed`) and runs its composed expert (Table 7).
Rollout run_task(int task, std::uint64_t seed, ExpertNoise noise = {});

// Random gripper movement from a random world that changes no object (no grasp, no drawer, lid or
// light change), `length` commands long; retried internally until it achieves nothing.
Rollout run_arbitrary(std::uint64_t seed, int length);

// Beyond the paper, arbitrary movement that mimics a motion: a decoy of motion `m`'s `video` replays the video's
// gripper path by teleport, the gripper open and holding nothing, while m's object stays put: the drawer or lid
// where it was, the block at a random spot on the table (from `seed`). A model that reads where the gripper is,
// and not what it holds, sees m; it is not m (motion -1). Only the motions that move an object have one
// (has_decoy): a reach or a button press without its object would still be that motion.
bool has_decoy(Motion m);
Rollout run_decoy(const Rollout& video, Motion m, std::uint64_t seed);

// Misordered videos: a later stage of a multi-stage task performed from the task's initial states
// (e.g. "reach the blue block" for "open the light then open the drawer then reach the blue block").
struct MisorderedCase {
  int task;
  int stage;                    // the stage performed out of order (>= 1)
  std::vector<Motion> motions;  // its motions that can run from the initial states
};
std::vector<MisorderedCase> misordered_cases();
Rollout run_misordered(const MisorderedCase& c, std::uint64_t seed);

}  // namespace victor::toyworld
