// The VICtoR reward functions of the experiments: the Stage baseline, the full model (MPE trained on
// motion-level videos only, §4.3) with its Table 3 ablations, `victor-task` (the same MPE objective
// on whole-task videos, §5.1 baseline 5), `victor-oracle` (a perfect MPE, the ceiling) and the two halves
// between them, `victor-oracle-motion` and `victor-oracle-progress`. Stages come from ground-truth object states,
// as the paper's policy training uses a ground-truth detector (§5.1).
#pragma once

#include <algorithm>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <unistd.h>
#include <vector>

#include "half_oracle.hpp"
#include "learned_reward.hpp"
#include "progress_memory.hpp"
#include "shaping.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/knowledge/decomposer.hpp"
#include "victor/knowledge/schema_json.hpp"
#include "victor/motion/evaluator.hpp"
#include "victor/motion/lambda_m.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/motion/text_table.hpp"
#include "victor/motion/trainer.hpp"
#include "victor/motion/validation.hpp"
#include "victor/reward/reward_model.hpp"
#include "videos.hpp"

namespace victor::rl {

// The MPE of `victor-toyworld train-reward` (its architecture and training recipe) with single-frame heads.
using VictorMpe = tw::LearnedMpe;
// train-reward's evaluator, reading progress through `Progress`.
template <class Progress>
using VictorEvaluator = tw::LearnedEvaluatorWith<Progress>;

// The heads of train-reward without their motion context: the paper's single frame. PPO learned far worse from
// the motion-context MPE although it recognises motions better (sum of mean success over the 11 tasks 0.57
// against 2.97; issue 5's notes), so `victor` keeps the single frame. With the context on the motion head alone
// (--context-lag 2 --motion-context-only) the sum was 1.93 against 4.64 (3 PPO seeds, video set 0): a policy's
// own movement steers the reading, so reaching down to the blue block read as placing it.
inline MpeHeadConfig single_frame_heads() {
  MpeHeadConfig h = tw::LearnedRewardSettings{}.heads;
  h.context_lag = 0;
  return h;
}

// train-reward's training recipe with, beyond the paper's L_total, the progress anchor to go at weight 4
// (MpeLossWeights::anchor, MpeTrainConfig::anchor_to_go): progress is pinned to how little of the motion remains,
// so the same progress reads the same in every scene. Against L_total alone, weight 1 raised the 11-task success
// sum (3 PPO seeds) from 3.82 to 4.86 on video set 0 (6 seeds), 2.90 to 4.36 on set 4, 2.91 to 3.77 on set 1 and
// 1.74 to 3.11 on set 2; weight 4 raised it again, from 4.41 to 5.42 on set 0, 4.36 to 5.34 on set 4 and 3.77 to
// 4.29 on set 1, the tasks of 3 motions or more the most (on set 0 from 1.17 to 3.43 over those 7), though the
// short tasks lost seeds. On set 0 weights 2, 6 and 8 summed 2.97, 3.32 and 3.99: the sum is noisy in the weight,
// and 4 is the best measured (issue 5's notes). The elapsed target (--anchor-elapsed) was worse than none. The
// comments below measured the other options on L_total alone.
inline MpeTrainConfig victor_training() {
  MpeTrainConfig t = tw::LearnedRewardSettings{}.mpe;
  t.weights.anchor = 4;
  t.anchor_to_go = true;
  return t;
}

enum class CandidateScore { concordance, falls };

struct MpeSettings {
  ConvEncoderConfig encoder = tw::LearnedRewardSettings{}.encoder;
  MpeHeadConfig heads = single_frame_heads();
  HashTextEncoder text = tw::LearnedRewardSettings{}.text;
  MpeTrainConfig train = victor_training();
  // The paper's per-frame argmax. With in_order (--in-order-motions) the 11-task success sum was 3.84 against the
  // argmax's 3.82 (6 PPO seeds, video set 0) and 2.52 against 2.90 (3 seeds, set 4), the oracle's potential where
  // the episodes end 6.72 against 6.88 and 5.91 against 6.07 (issue 5's notes). At twice Table 8's budget (3
  // seeds, set 0) it summed 5.94 against 7.21: it took the demo task from 0.03 to 0.35 but lost "open the box then
  // pick the blue block" (0 against 0.64), though it leaves that task's walls along the experts as they were.
  // With the progress anchor at weight 4 (victor_training) it summed 3.46 against 5.42 (3 seeds, set 0): the long
  // tasks lost most (drawer->light 0 against 0.67, box->light->pick 0 against 0.62). It did clear the walls of the
  // demo task's reach along its 16 experts (0, against 13 to 16 without it), yet that task stayed at 0.
  FilteredSelection selection = tw::LearnedRewardSettings{}.selection;
  float lambda_c = tw::LearnedRewardSettings{}.lambda_c;
  // MPEs trained from different seeds, of which `victor` keeps the one whose progress best ranks held-out motion
  // videos' frames by steps to go (the concordance of progress_scores); candidate 0 has train.seed itself. One, the
  // paper's, by default: keeping the best of 3 was not shown to raise PPO success. Against candidate 0 alone it
  // changed the sum of mean success over 4 short tasks (9 PPO seeds each) by -0.43, -0.25, 0, +0.28 and +0.62 on 5
  // video sets, a mean of +0.04 against a standard error of about 0.2 (issue 5's notes).
  int candidates = 1;
  // What `victor` keeps the candidate by, on the held-out motion videos: the highest progress concordance, or the
  // lowest progress falls (validation.hpp). Concordance by default, the score the notes above measured. Neither
  // chose better than the seed: of 3, against candidate 0, the 11-task success sum (3 PPO seeds) changed by -1.96,
  // 0, +0.63 and 0 by falls on video sets 0, 1, 2 and 4, and by -1.96, -0.29, +0.63 or untested (a tie) and 0 by
  // concordance; the candidates' scores differ by .001 to .012 (issue 5's notes).
  CandidateScore candidate_score = CandidateScore::concordance;
  // Instead of keeping one candidate, `victor` averages the potentials of all of them (MeanReward). Off: with 3,
  // the 4-task success sum (9 PPO seeds) was 1.71 and 1.22 on 2 video sets, against 2.09 and 0.95 for candidate 0
  // alone, at 3 times the MPE cost (issue 5's notes). With the anchor at weight 4, 3 candidates' progress still
  // fell on 16.4% of the experts' steps where the oracle's rose, against one's 17.9% (walls 130 against 134): their
  // errors are mostly shared, not seed noise that averaging removes.
  bool ensemble = false;
  // 0: `victor` and its ablations read progress as the paper does, WellPosedProgress{lambda_m}. In (0, 1]: through
  // CalibratedProgress, each motion on the range its training videos span, reading this at their mean end. Off:
  // at 1 the 4-task success sum (9 PPO seeds) rose from 2.09 and 0.95 to 2.03 and 1.55 on 2 video sets, pick the
  // blue block learned on both, but the sum over the 11 tasks (3 seeds) fell from 3.16 to 1.86 (issue 5's notes).
  // At 0.8 with PPO's entropy bonus 0.03: 4.58 against 4.64 on video set 0 (the oracle's reading of where the
  // policies end rose from 7.46 to 8.16), 2.67 against 2.90 on set 4 (it fell from 6.07 to 5.54).
  float calibrated_progress = 0;
  // 0: lambda_m chosen from the MPE's measured progress range (choose_lambda_m, the paper's "biggest range"; the
  // zoo logs it). Above 0: this one (Table 14 fixes 36 for its embeddings). With --skip-start-frame the chosen one
  // rose from 10.61 to 12.00 on video set 0; held at 10.61 the 11-task sum (3 PPO seeds) was 4.19 against skip's
  // 4.52 and the default's 5.42, so the wider scale is not why skip loses the multi-stage tasks (issue 5's notes).
  float lambda_m = 0;
  // With calibrated_progress: the schema motions read on their range, the others by WellPosedProgress{lambda_m}
  // (SelectedProgress). Empty: every motion. At 0.8 with the 6 block motions alone, the 11-task sum (3 seeds) was
  // 3.36 against the paper's 3.16 on video set 0 (pick the blue block 1.00 on every seed), but 1.68 against 1.74
  // on video set 4 (pick .28 against .29): not shown to help (issue 5's notes).
  std::vector<MotionId> calibrated_motions;
  // With selection.in_order, in (0, 1]: FilteredSelection::advance_bar from advance_bars(range, this), so that
  // motion* steps past the furthest motion read only once it was read this far along its measured range. 0: no bar.
  // Off: at 0.8 the 11-task success sum (6 PPO seeds, video set 0) was 4.56 against the argmax's 3.82 and
  // in_order's 3.84, the oracle's potential where the episodes end 7.04 against 6.88 and 6.72: about one standard
  // error; on video set 4 (3 seeds) it was 2.21 against 2.90 and 2.52 (issue 5's notes).
  float advance_progress = 0;
  // With advance_progress, in (0, advance_progress): FilteredSelection::lapse_bar from advance_bars(range, this).
  // Off: at 0.5 with the bar at 0.8, video set 4 (3 PPO seeds) summed 2.63 against the sticky bar's 2.21 and the
  // argmax's 2.90, the oracle's end potential 6.39 against 5.64 and 6.07: within noise (issue 5's notes).
  float lapse_progress = 0;
  // The range the advance bars and CalibratedProgress read: false, measured on the MPE's training videos; true, on
  // its held-out motion videos (those of the concordance score). The MPE fits its training videos closer than new
  // ones: train-reward's two-view MPE (10000 steps on make-dataset --views 2) read its validation videos of "reach
  // the blue block" and "lift the grasped blue block" at their last frame only 0.81 and 0.82 of the way along the
  // training range (medians of 15), so a bar at 0.8 of that range is missed by about half of the new videos
  // (issue 5's notes). lambda_m is chosen from the training range either way. Off: with the bar at 0.8 on video
  // set 0 (two views, 3 PPO seeds, five one-stage tasks) it summed 3.30 against 3.50, "pick the blue block" .33
  // against .55 and the move 0 in both; the gripper short of the block read the lift again (issue 5's notes).
  bool held_out_range = false;
  // How `victor` and its ablations read progress across an environment's frames in one motion* (progress_memory.hpp):
  // each frame on its own by default, as the paper does. Off: the 11-task success sum (3 PPO seeds, video set 0)
  // fell from 4.41 to 2.52 held (--held-progress) and to 3.43 with the moving average at 0.5 (--progress-ema 0.5).
  // Held, the policies of "open the box" ended where the reward read 0.41 and the oracle 0.31: they found the
  // frames whose progress spikes, and the memory kept them (issue 5's notes).
  ProgressMemory progress_memory;
  bool progress_bar = true;  // on stderr, when it is a terminal
};

// A trained MPE, its progress range (on its training videos, or the held-out ones with
// MpeSettings::held_out_range) and the lambda_m chosen from the training range.
struct TrainedMpe {
  VictorMpe model;
  ProgressRange range;
  float lambda_m = 36;
  std::uint64_t seed = 0;    // MpeTrainConfig::seed
  double concordance = -1;   // progress_scores on the validation videos, each -1 when not measured
  double falls = -1;
};

// The toy task's knowledge from the offline decomposer over the paper-sim schema (§4.1).
inline TaskKnowledge toy_task_knowledge(int task) {
  const auto schema = schemas::paper_sim();
  return decompose(schema, tw::task_names[std::size_t(task)], tw::SchemaMap(*schema).states(tw::task(task).initial));
}

// Trains an MPE on `videos` against `text` (one row per label, l^n last), with the arbitrary videos as
// negatives and, for motion labels, each motion's stage rivals and neighbours as its preferred l^{≠b}.
inline TrainedMpe train_mpe(const MpeSettings& s, const Matrix& text, const VideoSet& videos, const VideoSet& arbitrary,
                            std::vector<std::vector<MotionId>> rivals = {},
                            std::vector<std::vector<MotionId>> neighbours = {}) {
  nn::Rng rng(s.train.seed * 7919 + 11);
  VictorMpe model(ConvEncoder<float>(s.encoder, rng), std::size_t(text.cols()), s.heads, rng);
  MpeTrainer<VictorMpe> trainer(model, text, s.train, std::move(rivals), std::move(neighbours));
  trainer.train(videos.videos, arbitrary.videos, nn::ProgressBar(s.train.steps, "mpe", s.progress_bar && ::isatty(STDERR_FILENO)));
  ProgressRange range = measure_progress_range(model, text, std::span<const TrainingVideo>(videos.videos));
  const float lambda_m = s.lambda_m > 0 ? s.lambda_m : choose_lambda_m(range);
  return {std::move(model), std::move(range), lambda_m, s.train.seed};
}

// The training seed of candidate k of MpeSettings::candidates: train.seed for the first, independent streams after.
inline std::uint64_t candidate_seed(const MpeSettings& s, int k) {
  return k == 0 ? s.train.seed : tw::Rng::derive(s.train.seed, std::uint64_t(k));
}

// The full model: trained on motion-level videos only, scored on the held-out `validation` motion videos.
inline TrainedMpe train_victor(MpeSettings s, int candidate, const VideoSet& motions, const VideoSet& arbitrary,
                               const VideoSet& validation) {
  const auto schema = schemas::paper_sim();
  const Matrix text = motion_text_table(*schema, s.text);
  s.train.seed = candidate_seed(s, candidate);
  TrainedMpe mpe = train_mpe(s, text, motions, arbitrary, stage_rivals(*schema), stage_neighbours(*schema));
  const ProgressScores scores = progress_scores(mpe.model, text, validation.videos);
  if (scores.concordance.mean < 0)
    throw shape_error("train_victor: no motion has two validation videos to score the MPE's progress concordance on");
  mpe.concordance = scores.concordance.mean;
  mpe.falls = scores.falls.mean;
  if (s.held_out_range)
    mpe.range = measure_progress_range(mpe.model, text, std::span<const TrainingVideo>(validation.videos));
  return mpe;
}

// `victor-task`: the same objective with every task video labelled by its instruction.
inline Matrix task_text_table(const HashTextEncoder& text) {
  std::vector<std::string> texts(tw::task_names.begin(), tw::task_names.end());
  texts.push_back(arbitrary_movement_text);
  Matrix out;
  text.encode(texts, out);
  return out;
}

// How a `victor` pipeline reads its MPE: learned whole (`victor` and its ablations), or with one head's reading
// taken from the annotation (half_oracle.hpp): `victor-oracle-motion` and `victor-oracle-progress`.
enum class MpeReading { learned, oracle_motion, oracle_progress };

// The VICtoR pipeline for one task: ground-truth states -> ExactMatch stage -> the learned MPE, its progress read
// through `progress` -> Potential.
template <class Potential, MpeReading Reading, class Progress>
std::shared_ptr<RewardFunction> victor_pipeline(const TrainedMpe& mpe, const MpeSettings& s, Progress progress,
                                                int task, float gamma) {
  auto reward = [&]<class Evaluator>(Evaluator evaluator) -> std::shared_ptr<RewardFunction> {
    using Model = RewardModel<GroundTruthStates, ExactMatch, Evaluator, Potential>;
    return std::make_shared<ModelReward<Model>>(
        Model(GroundTruthStates{}, ExactMatch{}, std::move(evaluator), Potential{}, gamma), toy_task_knowledge(task),
        ObservationNeeds{.frames = true, .motion = Reading != MpeReading::learned});
  };
  if constexpr (Reading == MpeReading::oracle_motion) {
    // The given motion's progress on every frame (lambda_c below any confidence): the annotation's confidence
    // stands, and motion*'s selection rule has nothing to choose.
    using Learned = MotionProgressEvaluator<VictorMpe, HashTextEncoder, NegativeL2, WellPosedConfidence, Progress,
                                            GivenSelection>;
    Learned learned(mpe.model, s.text, NegativeL2{}, WellPosedConfidence{}, std::move(progress),
                    -std::numeric_limits<float>::infinity());
    return reward(HalfOracleEvaluator<OracleHalf::motion, Learned>(std::move(learned)));
  } else {
    using Learned = VictorEvaluator<Progress>;
    Learned learned(mpe.model, s.text, NegativeL2{}, WellPosedConfidence{}, std::move(progress), s.lambda_c,
                    with_advance_bars(s.selection, mpe.range, s.advance_progress, s.lapse_progress));
    if constexpr (Reading == MpeReading::learned) {
      if (s.progress_memory.active())
        return reward(RememberedProgressEvaluator<Learned>(std::move(learned), s.progress_memory));
      return reward(std::move(learned));
    } else {
      return reward(HalfOracleEvaluator<OracleHalf::progress, Learned>(std::move(learned)));
    }
  }
}

// The learned MPE read with the paper's WellPosedProgress{lambda_m}, or each motion (or each of
// MpeSettings::calibrated_motions) on its own range.
template <class Potential, MpeReading Reading = MpeReading::learned>
std::shared_ptr<RewardFunction> victor_reward(const TrainedMpe& mpe, const MpeSettings& s, int task, float gamma) {
  const WellPosedProgress paper{mpe.lambda_m};
  // The range read by the bars and by CalibratedProgress, checked here where the schema can name its motions.
  if (s.advance_progress != 0 || s.calibrated_progress != 0)
    check_progress_range(mpe.range, "victor: the MPE's progress range", schemas::paper_sim()->motions);
  if (s.calibrated_progress == 0) return victor_pipeline<Potential, Reading>(mpe, s, paper, task, gamma);
  CalibratedProgress calibrated(mpe.range, s.calibrated_progress);
  if (s.calibrated_motions.empty())
    return victor_pipeline<Potential, Reading>(mpe, s, std::move(calibrated), task, gamma);
  std::vector<bool> chosen(calibrated.motions());
  for (MotionId b : s.calibrated_motions) {
    if (b < 0 || std::size_t(b) >= chosen.size())
      throw shape_error("victor_reward: calibrated motion " + std::to_string(b) + " is outside the " +
                        std::to_string(chosen.size()) + " motions of the MPE");
    chosen[std::size_t(b)] = true;
  }
  return victor_pipeline<Potential, Reading>(mpe, s, SelectedProgress(std::move(calibrated), paper, std::move(chosen)),
                                             task, gamma);
}

// The same pipeline over several MPEs: one reward model each, their potentials averaged (MpeSettings::ensemble).
template <class Potential, MpeReading Reading = MpeReading::learned>
std::shared_ptr<RewardFunction> victor_reward(std::span<const TrainedMpe> mpes, const MpeSettings& s, int task,
                                              float gamma) {
  if (mpes.size() == 1) return victor_reward<Potential, Reading>(mpes.front(), s, task, gamma);
  std::vector<std::shared_ptr<RewardFunction>> members;
  for (const TrainedMpe& mpe : mpes) members.push_back(victor_reward<Potential, Reading>(mpe, s, task, gamma));
  return std::make_shared<MeanReward>(std::move(members));
}

// The Stage baseline: phi = the stage number of the ground-truth states; it needs neither frames nor the
// motion annotation (StageOnly reads no motion, so the evaluator sees none).
inline std::shared_ptr<RewardFunction> stage_reward(int task, float gamma) {
  using Model = RewardModel<GroundTruthStates, ExactMatch, OracleMotionEvaluator, StageOnly>;
  return std::make_shared<ModelReward<Model>>(Model({}, {}, {}, {}, gamma), toy_task_knowledge(task),
                                              ObservationNeeds{});
}

// `victor-oracle`: the full pipeline with a perfect Motion Progress Evaluator, the motion and its
// progress read off the world's geometry (toyworld::task_motion_at): the ceiling of `victor`.
inline std::shared_ptr<RewardFunction> oracle_reward(int task, float gamma) {
  return std::make_shared<ModelReward<OracleVictor>>(OracleVictor({}, {}, {}, {}, gamma), toy_task_knowledge(task),
                                                     ObservationNeeds{.motion = true});
}

// `victor-task`: phi = the well-posed progress of the frame towards the instruction, S(p, l^task).
class TaskMpeReward final : public ShapedPotential {
 public:
  TaskMpeReward(const TrainedMpe& mpe, const HashTextEncoder& text, int task)
      : mpe_(mpe.model), progress_{mpe.lambda_m} {
    const std::vector<std::string> instruction{std::string(tw::task_names[std::size_t(task)])};
    Matrix e;
    text.encode(instruction, e);
    instruction_ = e;
  }

 protected:
  void raw_potentials(std::span<const Observation> obs, std::span<float> out, std::size_t) override {
    frames_.clear();
    for (const auto& o : obs) frames_.push_back(o.frame);
    mpe_.forward(frames_, f_, m_, p_, tape_);
    for (std::size_t i = 0; i < obs.size(); ++i)
      out[i] = progress_(sim_(p_.row(Eigen::Index(i)), instruction_.row(0)));
  }

 private:
  VictorMpe mpe_;
  Matrix instruction_;
  NegativeL2 sim_;
  WellPosedProgress progress_;
  std::vector<ImageView> frames_;
  nn::Mat<float> f_, m_, p_;
  VictorMpe::tape_type tape_;
};

}  // namespace victor::rl
