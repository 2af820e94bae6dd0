// The learned VICtoR reward model of the toy world (issue 4): the Motion Progress Evaluator and the
// object-state classifier trained on the dataset's motion-level videos, saved together in one safetensors
// file, and composed into a RewardModel with the classifier as state estimator and the MPE as evaluator; and the
// MPE alone, as experiment's `victor` reward reads it.
#pragma once

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "dataset.hpp"
#include "observation.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/conv_encoder.hpp"
#include "victor/knowledge/schema_json.hpp"
#include "victor/motion/checkpoint.hpp"
#include "victor/motion/evaluator.hpp"
#include "victor/motion/lambda_m.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/motion/trainer.hpp"
#include "victor/reward/reward_model.hpp"
#include "victor/stage/classifier_states.hpp"

namespace victor::toyworld {

using LearnedMpe = MotionProgressModel<ConvEncoder<float>>;
// Motion* through FilteredSelection, whose stickiness 0 (LearnedRewardSettings::selection) is the paper's
// per-frame argmax; eval-reward --stickiness measures the filtered rule without retraining. Progress is read
// through `Progress`: the paper's WellPosedProgress, or CalibratedProgress (eval-reward --calibrated-progress).
template <class Progress>
using LearnedEvaluatorWith =
    MotionProgressEvaluator<LearnedMpe, HashTextEncoder, NegativeL2, WellPosedConfidence, Progress, FilteredSelection>;
using LearnedEvaluator = LearnedEvaluatorWith<WellPosedProgress>;
template <class Progress>
using LearnedVictorWith = RewardModel<ClassifierStates<>, ExactMatch, LearnedEvaluatorWith<Progress>, Hierarchical>;
using LearnedVictor = LearnedVictorWith<WellPosedProgress>;

// Architecture and training defaults, sized to train on 2 cores in under 10 minutes. Channels {16, 32, 64}
// reached 0.89 motion accuracy where {8, 16, 32} reached 0.84, and a 256-wide f with 256-wide heads 0.88;
// drawing every negative among a motion's stage rivals (rival_negatives = 1) fell to 0.86 (issue 4's notes).
// A motion context of 2 frames raised it to 0.97: single frames cannot tell lifting the block from placing it
// down, or moving it from placing it, since only the direction differs. Its encoder pass over the context frames
// doubles a step's arithmetic, which the convolutions' parallel blocks win back on 2 cores.
// The frame sizes, in pixels a side, the MPE trains at: experiment's --frame-size and train-reward's dataset.
inline constexpr int smallest_mpe_frame = 32, largest_mpe_frame = 256;

struct LearnedRewardSettings {
  // train-reward sets the encoder's input to the dataset's frame size.
  ConvEncoderConfig encoder{.input = 64, .channels = {16, 32, 64}, .kernel = 4, .stride = 2, .pad = 1, .hidden = {}, .dim = 128};
  MpeHeadConfig heads{.hidden = {128}, .context_lag = 2};
  HashTextEncoder text{};
  MpeTrainConfig mpe{.steps = 5000, .motion_videos = 32, .arbitrary_videos = 8, .adam = {.lr = 1e-3}, .final_lr = 0.05};
  StateClassifierConfig states{};
  StateTrainConfig state_train{.steps = 6000, .batch = 64, .adam = {.lr = 1e-3}};
  // ClassifierStates' hold margins, tuned per object on the training videos among these (tune_hold_margins): a
  // held block keeps the support it was lifted from. Clear crops give relevance margins of 16 and more, a held
  // block's mostly below 2. Checkpoints older than the tuning use the fallback for every object.
  std::vector<float> hold_margin_candidates{0, 0.5f, 1, 1.5f, 2, 3, 4, 6, 8, 10, 12, 16};
  float state_hold_margin = 3;
  // Motion selection: the paper's per-frame argmax. Filtering (stickiness 0.7, the best along the train split's task
  // videos) makes the motion right on more validation frames (0.908 against 0.893 on motion videos, 0.940 against
  // 0.926 along task videos), but PPO learned worse from a filtered reward (issue 5's notes).
  FilteredSelection selection{.stickiness = 0};
  float lambda_c = 0.2f;  // the confidence gate (Table 14)
};

// One dataset episode as a TrainingVideo: views into the reader's mapping, states and boxes in the schema's indices.
inline TrainingVideo episode_video(const DatasetReader& data, std::size_t e, const SchemaMap& map) {
  const EpisodeInfo& info = data.episode(e);
  TrainingVideo v;
  v.motion = info.kind == EpisodeKind::motion ? map.motion(Motion(info.motion)) : arbitrary_motion;
  for (std::size_t i = 0; i < info.frame_count; ++i) {
    const FrameLabel l = data.label(e, i);
    v.frames.push_back(data.frame(e, i));
    v.states.push_back(map.states(l.states));
    v.boxes.push_back(map.boxes(l.boxes));
  }
  return v;
}

inline std::vector<TrainingVideo> episode_videos(const DatasetReader& data, EpisodeKind kind, const SchemaMap& map) {
  std::vector<TrainingVideo> out;
  for (std::size_t e : data.episodes_of(kind)) out.push_back(episode_video(data, e, map));
  return out;
}

// Hold margins and progress distances are lengths: finite and never negative.
inline bool finite_nonnegative(const nlohmann::json& v) {
  return v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() >= 0;
}

// The per-object hold margins in a checkpoint's metadata.
inline std::vector<float> read_hold_margins(const safetensors::File& f, const std::filesystem::path& path, std::size_t objects) {
  const auto it = f.metadata().find("state_hold_margins");
  if (it == f.metadata().end()) return std::vector<float>(objects, LearnedRewardSettings{}.state_hold_margin);
  const auto where = "checkpoint '" + path.string() + "': metadata 'state_hold_margins' ";
  const auto j = nlohmann::json::parse(it->second, nullptr, false);
  if (!j.is_array() || j.size() != objects)
    throw format_error(where + "must be an array of " + std::to_string(objects) + " numbers, got '" + it->second + "'");
  std::vector<float> out;
  for (const auto& m : j) {
    if (!finite_nonnegative(m))
      throw format_error(where + "holds '" + m.dump() + "', expected a finite number >= 0");
    out.push_back(m.get<float>());
  }
  return out;
}

// The lambda_m in a checkpoint's metadata: Table 14's 36 in checkpoints older than choose_lambda_m.
inline float read_lambda_m(const safetensors::File& f, const std::filesystem::path& path) {
  const auto it = f.metadata().find("lambda_m");
  if (it == f.metadata().end()) return WellPosedProgress{}.lambda_m;
  const auto j = nlohmann::json::parse(it->second, nullptr, false);
  const float v = j.is_number() ? j.get<float>() : NAN;
  if (!(v > 0) || !std::isfinite(v))
    throw format_error("checkpoint '" + path.string() + "': metadata 'lambda_m' holds '" + it->second +
                       "', expected a finite number > 0");
  return v;
}

// The ProgressRange in a checkpoint's metadata (nullopt in checkpoints older than it): per motion the mean start
// and end distance, null for a motion without videos, and the video count.
inline std::optional<ProgressRange> read_progress_range(const safetensors::File& f, const std::filesystem::path& path,
                                                        std::size_t motions) {
  const auto it = f.metadata().find("progress_range");
  if (it == f.metadata().end()) return std::nullopt;
  const auto where = "checkpoint '" + path.string() + "': metadata 'progress_range' ";
  const auto j = nlohmann::json::parse(it->second, nullptr, false);
  const auto column = [&](const char* key) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_array() || j[key].size() != motions)
      throw format_error(where + "must hold arrays 'start', 'end' and 'videos' of " + std::to_string(motions) +
                         " entries (one per motion), got '" + it->second.substr(0, 200) + "'");
    return j[key];
  };
  const auto start = column("start"), end = column("end"), videos = column("videos");
  constexpr long long most_videos = 1000000000;
  ProgressRange r;
  for (std::size_t b = 0; b < motions; ++b) {
    const auto bad = [&](const std::string& what) {
      return format_error(where + "motion " + std::to_string(b) + ": " + what);
    };
    const auto& count = videos[b];
    if (!count.is_number_integer() || count.get<long long>() < 0 || count.get<long long>() > most_videos)
      throw bad("video count '" + count.dump() + "', expected an integer in [0, " + std::to_string(most_videos) + "]");
    r.videos.push_back(count.get<int>());
    // measure_progress_range leaves NaN for a motion without videos, which JSON writes as null.
    const auto distance = [&](const nlohmann::json& v) {
      if (r.videos.back() == 0) {
        if (!v.is_null()) throw bad("distance '" + v.dump() + "' without videos, expected null");
        return std::nan("");
      }
      if (!finite_nonnegative(v)) throw bad("distance '" + v.dump() + "', expected a finite number >= 0");
      return v.get<double>();
    };
    r.start.push_back(distance(start[b]));
    r.end.push_back(distance(end[b]));
  }
  return r;
}

// The metadata entry "format" of a checkpoint: "victor-learned-reward" (train-reward) or "victor-mpe"
// (experiment); empty when it has none.
inline std::string checkpoint_format(const safetensors::File& f) {
  const auto it = f.metadata().find("format");
  return it == f.metadata().end() ? std::string() : it->second;
}

// What a checkpoint's metadata 'format' holds and what was expected there, for the refusal of a file of another.
inline std::string format_mismatch(const std::string& got, const std::string& expected) {
  return "metadata 'format' is " + (got.empty() ? std::string("missing") : "\"" + got + "\"") + ", expected " +
         expected;
}

inline void expect_format(const safetensors::File& f, const std::filesystem::path& path, const std::string& format,
                          const std::string& what) {
  if (const std::string got = checkpoint_format(f); got != format)
    throw format_error("checkpoint '" + path.string() + "': not " + what + " (" +
                       format_mismatch(got, "\"" + format + "\"") + ")");
}

// The frame size an MPE's encoder reads, "WxH" (H is W times the views stacked).
inline std::string frame_size(const ConvEncoderConfig& e) {
  return std::to_string(e.input) + "x" + std::to_string(e.height());
}

// The MPE and what reads it: its text encoder, lambda_m, progress range, motion selection and confidence gate.
// The MPE half of a LearnedReward, and alone a "victor-mpe" checkpoint: the MPE an experiment's `victor` reward
// read (experiment writes it beside its results), whose stages come from ground-truth object states, as the
// policies' do (§5.1).
struct MpeCheckpoint {
  HashTextEncoder text;
  LearnedMpe mpe;
  FilteredSelection selection = LearnedRewardSettings{}.selection;
  float lambda_c = LearnedRewardSettings{}.lambda_c;
  float lambda_m = WellPosedProgress{}.lambda_m;  // set with choose_lambda_m by train-reward and experiment
  // The MPE's progress range on its training videos, which lambda_m was chosen from; for CalibratedProgress.
  std::optional<ProgressRange> progress_range;
  // With selection.in_order, in (0, 1]: selection.advance_bar from advance_bars(progress range, this); 0: none.
  float advance_progress = 0;
  // With advance_progress, in (0, advance_progress): selection.lapse_bar from advance_bars(progress range, this).
  float lapse_progress = 0;
  std::vector<std::string> motion_names;  // the schema's, by MotionId (load sets them): an ill-posed range names one

  template <class Progress>
  LearnedEvaluatorWith<Progress> evaluator(Progress progress) const {
    // range() only when asked for: a checkpoint older than its progress range still reads without a bar.
    FilteredSelection barred =
        advance_progress != 0 ? with_advance_bars(selection, range(), advance_progress, lapse_progress) : selection;
    return LearnedEvaluatorWith<Progress>(mpe, text, {}, {}, std::move(progress), lambda_c, std::move(barred));
  }

  // Each motion read on its own range (CalibratedProgress).
  CalibratedProgress calibrated_progress(float at_end = 1) const { return CalibratedProgress(range(), at_end); }

  // The stored progress range. Throws victor::format_error when the checkpoint predates it, and
  // victor::shape_error, naming the motion, when a motion's range is ill-posed (check_progress_range).
  const ProgressRange& range() const {
    if (!progress_range)
      throw format_error("MPE checkpoint: no progress range (a checkpoint older than 'progress_range'); retrain it");
    check_progress_range(*progress_range, "MPE checkpoint: progress range", motion_names);
    return *progress_range;
  }

  // "mpe.*" tensors with the architecture, and the text encoder, lambda_m and the progress range in the metadata.
  void write(safetensors::Writer& w) {
    w.metadata("text_encoder", to_json(text).dump());
    w.metadata("lambda_m", nlohmann::json(lambda_m).dump());
    if (progress_range)
      w.metadata("progress_range", nlohmann::json{{"start", progress_range->start},
                                                  {"end", progress_range->end},
                                                  {"videos", progress_range->videos}}.dump());
    write_mpe(w, mpe, "mpe.");
  }

  static MpeCheckpoint read(const safetensors::File& f, const std::filesystem::path& path, const Schema& schema) {
    HashTextEncoder text = hash_text_encoder(f, "text_encoder");
    LearnedMpe mpe = read_mpe<ConvEncoder<float>>(f, "mpe.");
    if (mpe.text_dim() != text.dim())
      throw format_error("checkpoint '" + path.string() + "': heads of width " + std::to_string(mpe.text_dim()) +
                         " but a text encoder of width " + std::to_string(text.dim()));
    MpeCheckpoint out{text, std::move(mpe)};
    out.lambda_m = read_lambda_m(f, path);
    out.progress_range = read_progress_range(f, path, schema.motions.size());
    out.motion_names = schema.motions;
    return out;
  }

  // A "victor-mpe" file of the MPE alone (a LearnedReward's without its state classifier); `provenance`, a JSON
  // object, says where the MPE comes from (eval-reward prints it back).
  void save_mpe(const std::filesystem::path& path, const nlohmann::json& provenance = nlohmann::json::object()) {
    safetensors::Writer w;
    w.metadata("format", "victor-mpe");
    w.metadata("provenance", provenance.dump());
    write(w);
    w.save(path);
  }

  static MpeCheckpoint load(const std::filesystem::path& path, const Schema& schema) {
    return load(safetensors::open(path), path, schema);
  }
  // From `f`, opened from `path`: a caller that also reads its format or provenance opens it once.
  static MpeCheckpoint load(const safetensors::File& f, const std::filesystem::path& path, const Schema& schema) {
    expect_format(f, path, "victor-mpe", "a victor MPE");
    return read(f, path, schema);
  }
};

// The provenance a victor-mpe checkpoint stores (MpeCheckpoint::save), or an empty object.
inline nlohmann::json read_provenance(const safetensors::File& f, const std::filesystem::path& path) {
  const auto it = f.metadata().find("provenance");
  if (it == f.metadata().end()) return nlohmann::json::object();
  auto j = nlohmann::json::parse(it->second, nullptr, false);
  if (!j.is_object())
    throw format_error("checkpoint '" + path.string() + "': metadata 'provenance' holds '" + it->second.substr(0, 200) +
                       "', expected a JSON object");
  return j;
}

// The MPE and the object-state classifier: train-reward's "victor-learned-reward" file.
struct LearnedReward : MpeCheckpoint {
  StateClassifier<float> states;
  std::vector<float> hold_margins;  // one per object

  LearnedVictor reward_model() const { return reward_model(WellPosedProgress{lambda_m}); }
  template <class Progress>
  LearnedVictorWith<Progress> reward_model(Progress progress) const {
    return LearnedVictorWith<Progress>(ClassifierStates<>(states, {}, hold_margins), ExactMatch{},
                                       evaluator(std::move(progress)));
  }

  // One file: "mpe.*" and "state.*" tensors, the architecture, text encoder, lambda_m and the progress range in the
  // metadata, and optionally the MPE trainer's state for resuming.
  template <class Trainer = MpeTrainer<LearnedMpe>>
  void save(const std::filesystem::path& path, const Trainer* trainer = nullptr) {
    safetensors::Writer w;
    w.metadata("format", "victor-learned-reward");
    w.metadata("state_hold_margins", nlohmann::json(hold_margins).dump());
    write(w);
    write_state_classifier(w, states, "state.");
    if (trainer) trainer->save_state(w, "mpe.");
    w.save(path);
  }

  static LearnedReward load(const std::filesystem::path& path, const Schema& schema) {
    return load(safetensors::open(path), path, schema);
  }
  static LearnedReward load(const safetensors::File& f, const std::filesystem::path& path, const Schema& schema) {
    expect_format(f, path, "victor-learned-reward", "a victor learned reward model");
    MpeCheckpoint mpe = read(f, path, schema);
    StateClassifier<float> states = read_state_classifier(f, "state.", schema, mpe.text);
    std::vector<float> hold_margins = read_hold_margins(f, path, states.object_count());
    return {std::move(mpe), std::move(states), std::move(hold_margins)};
  }
};

}  // namespace victor::toyworld
