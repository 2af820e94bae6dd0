// The reward functions of the experiments, selectable by name, and the training of the learned ones
// from videos made in memory: `victor` on motion-level videos only, the baselines on full-length
// task videos (Appendix D, "Training Data Details").
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "liv.hpp"
#include "lorel.hpp"
#include "victor_models.hpp"

namespace victor::rl {

// Every name `experiment --rewards` accepts, in the order of the paper's tables, then the ceiling and its halves.
inline const std::vector<std::string>& reward_names() {
  static const std::vector<std::string> names = {
      "sparse", "stage", "liv", "lorel", "victor-task", "victor", "victor-stage", "victor-stage-motion",
      "victor-oracle", "victor-oracle-motion", "victor-oracle-progress"};
  return names;
}

// Throws victor::parse_error naming the first of `names` that reward_names() lacks, and the names it has.
inline void check_reward_names(const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (std::find(reward_names().begin(), reward_names().end(), n) == reward_names().end()) {
      std::string known;
      for (const auto& k : reward_names()) known += (known.empty() ? "" : ", ") + k;
      throw parse_error("unknown reward \"" + n + "\"; known rewards: " + known);
    }
}

struct ZooSettings {
  int per_motion = 150;  // motion-level videos per motion (the paper's 150)
  int per_task = 150;    // full-length videos per task (the paper's 150)
  int arbitrary = 150;   // arbitrary-movement videos, the negatives of L_mcn
  int arbitrary_length = 20;
  // Beyond the paper: decoys per motion that moves an object (add_decoy_videos), joining the arbitrary videos.
  // With 0, the paper's, the trained policy of "open the drawer then move the blue block to the drawer" parked the
  // empty gripper low over the open tray, where the motion head read "place the blue block down to the drawer" and
  // the potential was 0.92 of the task's. Off: 17 cut that reading from about half of the policy's frames after the
  // drawer to a tenth, but the policy then stalled at the handle or by the block, and the 11-task sum (3 PPO
  // seeds, video set 0) fell from 3.16 to 2.77. Re-measured on 6 seeds of set 0: 3.42 against 3.82, though they
  // turned on "open the light then open the drawer then reach the blue block" (0.49 against 0; issue 5's notes).
  int decoys = 0;
  // Frames are rendered at frame x frame (--frame-size), and the MPE reads them at that size: the zoo sets
  // mpe.encoder.input and input_height from frame and views, since the encoder would resample any other size.
  int frame = 64;
  // Beyond the paper: camera views per frame (toyworld::Renderer), stacked (--views). 1, the paper's single
  // camera: drawer and box policies park along the front camera's line of sight, where only the gripper's shadow
  // moves. Off: with 2 the MPE's progress fell against the oracle's on 14.6% of the experts' steps (17.7% with
  // 1), open the box and open the drawer were learned on every PPO seed (1.00 and 0.98, against 0.33 and 0.33),
  // but reach the blue block and move it to the drawer fell to 0.22 and 0 (1.00 and 0.94) and the 11-task sum
  // (3 PPO seeds, video set 0) was 4.94 against 5.42, with PPO at about 2000 steps/s against 3800 (issue 5's
  // notes).
  int views = 1;
  double validation_share = 0.2;  // held-out motion videos per motion, as a share of per_motion (at least 2)
  // Beyond the paper: the share of motion videos (training and held-out) that start where another object's stage
  // has just ended (motion_videos' `handover`). With 0, the paper's, a stage's first motion is seen only from
  // random starts, and at a stage change the learned motion head read "open the drawer then move the blue block
  // to the drawer"'s last motion while the gripper was still at the handle. Off: at 0.5 that misreading stayed
  // (one frame instead of two) and the sum of victor's mean success over the 11 tasks (3 PPO seeds) fell from
  // 3.16 to 1.97; with --in-order-motions, 4.21 against in_order's 4.38 and the argmax's 4.64 (video set 0;
  // issue 5's notes). With the progress anchor at weight 4, 0.25 summed 5.11 against 5.42 (3 PPO seeds, set 0)
  // and 4.40 against 5.34 on set 4: along 16 expert demonstrations of that task, its reach met 2 walls (13 to 16
  // in the runs without it), but its policies still stopped short of the blue block, where the empty gripper read
  // "lift the grasped blue block".
  double handover_starts = 0;
  // Beyond the paper: motion videos begin one step in, without their start frame. A chained motion's start is its
  // predecessor's last frame (random_start runs the chain), so "lift the grasped blue block" is taught on the open
  // gripper at the block that ends every "reach the blue block". Off: skipping it, the 5 one-stage tasks gained
  // (3 PPO seeds: 4.22 against 2.93 on video set 0, 3.15 against 2.48 on set 4) but the 6 of two stages or more
  // lost (0.30 against 2.49, 1.32 against 2.86), so the 11-task sum fell, 4.52 against 5.42 and 4.48 against 5.34.
  // Skipping it for the chained motions alone (all but the reaches and the press; tried, not kept) did the same on
  // set 0: 3.81 and 0.36, a sum of 4.18. On set 1: 4.48 against 4.29 (one-stage 2.85 against 2.84). "open the drawer
  // then open the light" was 0 on every seed of five of the six rows with it (.32 with --lambda-m 10.61; .33 to .67
  // without), its policies stopping in "reach and push down the button". With --calibrated-progress 0.8, set 0
  // summed 5.16 (issue 5's notes).
  bool skip_start_frame = false;
  // Every shaped reward is r_t = gamma * phi(o_t) - phi(o_{t-1}). The paper's is 1 (§4.4); Ng et al.'s policy
  // invariance needs PPO's discount, but 0.99 lowered victor's 4-task success sum (9 PPO seeds) from 2.09 to 1.17
  // on video set 0 (issue 5's notes).
  float shaping_gamma = 1;
  MpeSettings mpe;
  LivSettings liv;
  LorelSettings lorel;
  std::uint64_t seed = 0;
  int threads = 2;
};

class RewardZoo {
 public:
  // Makes the videos and trains every model that `names` need, `threads` models at a time.
  RewardZoo(const ZooSettings& s, const std::vector<std::string>& names, std::ostream* log)
      : settings_(reading_frames(s)) {
    check_reward_names(names);
    auto wants = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) != names.end(); };
    const bool victor = wants("victor") || wants("victor-stage") || wants("victor-stage-motion") ||
                        wants("victor-oracle-motion") || wants("victor-oracle-progress");
    const bool tasks = wants("liv") || wants("lorel") || wants("victor-task");
    if (victor) {
      say(log, "making motion-level videos (" + std::to_string(s.per_motion) + " per motion) ...");
      motions_ = motion_videos(*schemas::paper_sim(), s.per_motion, frame(), s.seed * 3 + 1, s.handover_starts,
                               s.skip_start_frame);
      // Scores the MPE candidates (MpeSettings::candidates) on videos none of them trained on.
      const int held_out = std::max(2, int(std::lround(s.per_motion * s.validation_share)));
      validation_ = motion_videos(*schemas::paper_sim(), held_out, frame(), tw::Rng::derive(s.seed * 3 + 1, 1),
                                  s.handover_starts, s.skip_start_frame);
    }
    if (victor || wants("victor-task")) {
      arbitrary_ = arbitrary_videos(*schemas::paper_sim(), s.arbitrary, s.arbitrary_length, frame(), s.seed * 3 + 2);
      if (s.decoys > 0)
        add_decoy_videos(arbitrary_, *schemas::paper_sim(), s.decoys, frame(), tw::Rng::derive(s.seed * 3 + 2, 1));
    }
    if (tasks) {
      say(log, "making full-length task videos (" + std::to_string(s.per_task) + " per task) ...");
      tasks_ = task_videos(*schemas::paper_sim(), s.per_task, frame(), s.seed * 3 + 3);
    }
    std::vector<std::pair<std::string, std::function<void()>>> jobs;
    const int candidates = victor ? std::max(1, s.mpe.candidates) : 0;
    auto victors = std::vector<std::optional<TrainedMpe>>(std::size_t(candidates));
    for (int k = 0; k < candidates; ++k)
      jobs.emplace_back("victor MPE (motion videos" + (candidates > 1 ? ", candidate " + std::to_string(k + 1) : "") + ")",
                        [&, k] { victors[std::size_t(k)].emplace(train_victor(settings_.mpe, k, motions_, arbitrary_, validation_)); });
    if (wants("victor-task"))
      jobs.emplace_back("victor-task MPE (task videos)",
                        [&] { task_mpe_.emplace(train_mpe(settings_.mpe, task_text_table(s.mpe.text), tasks_, arbitrary_)); });
    if (wants("liv")) jobs.emplace_back("LIV (task videos)", [&] { liv_.emplace(train_liv(s.liv, tasks_)); });
    if (wants("lorel")) jobs.emplace_back("LOReL (task videos)", [&] { lorel_.emplace(train_lorel(s.lorel, tasks_)); });
    for (const auto& j : jobs) say(log, "training " + j.first + " ...");
    if (jobs.size() > 1) settings_.mpe.progress_bar = false;  // one bar per line: only when training alone
    run_parallel(jobs.size(), std::max(1, s.threads), [&](std::size_t i) { jobs[i].second(); });
    if (victor) keep(victors, log);
    if (!jobs.empty()) say(log, "reward models trained");
  }

  tw::FrameFormat frame() const { return {settings_.frame, settings_.views}; }
  // The settings the models were trained with: the given ones, the MPE's input read from the frame format.
  const ZooSettings& settings() const { return settings_; }
  const VideoSet& task_demos() const { return tasks_; }

  // Writes the MPE `victor` and its ablations read as a victor-mpe checkpoint eval-reward measures,
  // DIR/victor_mpe.safetensors (with MpeSettings::ensemble, victor_mpe_K.safetensors for each candidate K), with
  // `provenance` and the MPE's seed, concordance, falls and range in its provenance. None without a trained `victor`.
  std::vector<std::filesystem::path> save_victor_mpes(const std::filesystem::path& dir,
                                                      nlohmann::json provenance) const {
    std::vector<std::filesystem::path> written;
    for (std::size_t k = 0; k < victor_.size(); ++k) {
      const TrainedMpe& t = victor_[k];
      tw::MpeCheckpoint c{settings_.mpe.text, t.model};
      c.lambda_m = t.lambda_m;
      c.progress_range = t.range;
      provenance["mpe_seed"] = t.seed;
      provenance["concordance"] = t.concordance;
      provenance["progress_falls"] = t.falls;
      provenance["progress_range_videos"] = settings_.mpe.held_out_range ? "held-out" : "training";
      const std::string suffix = victor_.size() > 1 ? "_" + std::to_string(k + 1) : "";
      written.push_back(dir / ("victor_mpe" + suffix + ".safetensors"));
      c.save_mpe(written.back(), provenance);
    }
    return written;
  }

  // A fresh reward function for one task; safe to call from several threads.
  std::shared_ptr<RewardFunction> make(const std::string& name, int task) const {
    if (name == "sparse") return std::make_shared<SparseReward>();
    const float gamma = settings_.shaping_gamma;
    if (name == "stage") return stage_reward(task, gamma);
    if (name == "victor-oracle") return oracle_reward(task, gamma);
    if (name == "victor") return victor_reward<Hierarchical>(victor_mpes(name), settings_.mpe, task, gamma);
    if (name == "victor-stage") return victor_reward<StageOnly>(victor_mpes(name), settings_.mpe, task, gamma);
    if (name == "victor-stage-motion") return victor_reward<StageMotion>(victor_mpes(name), settings_.mpe, task, gamma);
    if (name == "victor-oracle-motion")
      return victor_reward<Hierarchical, MpeReading::oracle_motion>(victor_mpes(name), settings_.mpe, task, gamma);
    if (name == "victor-oracle-progress")
      return victor_reward<Hierarchical, MpeReading::oracle_progress>(victor_mpes(name), settings_.mpe, task, gamma);
    std::shared_ptr<ShapedPotential> r;
    if (name == "victor-task") r = std::make_shared<TaskMpeReward>(need(task_mpe_, name), settings_.mpe.text, task);
    else if (name == "liv") r = std::make_shared<LivReward>(need(liv_, name), settings_.liv.text, task);
    else if (name == "lorel") r = std::make_shared<LorelReward>(need(lorel_, name), settings_.lorel.text, task);
    else throw parse_error("unknown reward \"" + name + "\"");
    r->calibrate(tasks_, task);
    r->shape_with(gamma);
    return r;
  }

  // Runs body(0..count-1) on `threads` threads.
  static void run_parallel(std::size_t count, int threads, const std::function<void(std::size_t)>& body) {
    std::atomic<std::size_t> next{0};
    std::vector<std::exception_ptr> errors(count);
    auto worker = [&] {
      for (std::size_t i; (i = next++) < count;) {
        try {
          body(i);
        } catch (...) {
          errors[i] = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::min<int>(threads, int(count)); ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    for (auto& e : errors)
      if (e) std::rethrow_exception(e);
  }

 private:
  // The MPE reads frames as they are rendered: the encoder's input is a view's width, its height the views'.
  static ZooSettings reading_frames(ZooSettings s) {
    s.mpe.encoder.input = s.frame;
    s.mpe.encoder.input_height = s.views > 1 ? s.views * s.frame : 0;
    return s;
  }
  static error untrained(const std::string& name) {
    return error("RewardZoo: the model of reward \"" + name + "\" was not trained (name it in --rewards)");
  }
  template <class M>
  static const M& need(const std::optional<M>& m, const std::string& name) {
    if (!m) throw untrained(name);
    return *m;
  }
  std::span<const TrainedMpe> victor_mpes(const std::string& name) const {
    if (victor_.empty()) throw untrained(name);
    return victor_;
  }
  // `victor` keeps the candidate of best MpeSettings::candidate_score (the first among equals), or all of them to
  // average with MpeSettings::ensemble.
  void keep(std::vector<std::optional<TrainedMpe>>& victors, std::ostream* log) {
    const bool by_falls = settings_.mpe.candidate_score == CandidateScore::falls;
    auto better = [&](const TrainedMpe& a, const TrainedMpe& b) {
      return by_falls ? a.falls < b.falls : a.concordance > b.concordance;
    };
    std::size_t best = 0;
    std::string scores;
    for (std::size_t k = 0; k < victors.size(); ++k) {
      if (better(*victors[k], *victors[best])) best = k;
      char score[128];
      std::snprintf(score, sizeof score, "%s%.3f, falls %.3f (seed %llu, lambda_m %.2f)", k ? "; " : "",
                    victors[k]->concordance, victors[k]->falls, static_cast<unsigned long long>(victors[k]->seed),
                    double(victors[k]->lambda_m));
      scores += score;
    }
    const bool all = settings_.mpe.ensemble && victors.size() > 1;
    say(log, "victor MPE progress concordance on held-out motion videos: " + scores +
                 (all ? "; averaging the potentials of all " + std::to_string(victors.size()) + " candidates"
                  : victors.size() > 1 ? "; keeping candidate " + std::to_string(best + 1) + " by its " +
                                             (by_falls ? "falls" : "concordance")
                                       : ""));
    for (std::size_t k = 0; k < victors.size(); ++k)
      if (all || k == best) victor_.push_back(std::move(*victors[k]));
  }
  static void say(std::ostream* log, const std::string& line) {
    if (log) *log << "[rewards] " << line << std::endl;
  }

  ZooSettings settings_;
  VideoSet motions_, validation_, arbitrary_, tasks_;
  std::vector<TrainedMpe> victor_;  // one, or every candidate with MpeSettings::ensemble
  std::optional<TrainedMpe> task_mpe_;
  std::optional<LivModel> liv_;
  std::optional<LorelModel> lorel_;
};

}  // namespace victor::rl
