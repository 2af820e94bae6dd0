// victor-toyworld eval-reward: measures a trained reward model on the validation split (or the train split) and
// prints one JSON object: motion accuracy among each stage's candidates (as deployed, and the paper's per-frame
// argmax), object-state accuracy, the Spearman correlation of phi with time on successful task videos, and how
// often misordered videos advanced the stage; and how far along its stored range each motion is read in the
// task videos; and on its motion videos, the two scores experiment's --mpe-candidates chooses an MPE by
// (progress concordance and falls). --curves PNG also draws phi along the task videos, a panel per task.
// --calibrated-progress E reads progress as experiment's option of that name does
// (CalibratedProgress on the checkpoint's progress range), so phi's correlation can be compared. The model is
// train-reward's (its stages from its object-state classifier) or the MPE an experiment's `victor` reward read
// (a victor-mpe checkpoint: its stages from the dataset's ground-truth states, as in the experiment, §5.1);
// --states ground-truth reads train-reward's model so too.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "learned_reward.hpp"
#include "plot/line_chart.hpp"
#include "tasks.hpp"
#include "victor/knowledge/decomposer.hpp"
#include "victor/motion/text_table.hpp"
#include "victor/motion/validation.hpp"
#include "victor/stage/ground_truth_states.hpp"

namespace victor::toyworld {
namespace {

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](auto a, auto b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < idx.size();) {  // ties share their average rank
    std::size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = 0.5 * double(i + j);
    i = j + 1;
  }
  return r;
}

// Spearman's rho of the series against its time index.
double spearman_with_time(const std::vector<double>& y) {
  std::vector<double> t(y.size());
  std::iota(t.begin(), t.end(), 0.0);
  const auto a = ranks(y), b = ranks(t);
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / double(a.size());
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / double(b.size());
  double num = 0, da = 0, db = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (a[i] - ma) * (b[i] - mb);
    da += (a[i] - ma) * (a[i] - ma);
    db += (b[i] - mb) * (b[i] - mb);
  }
  return da > 0 && db > 0 ? num / std::sqrt(da * db) : 0.0;
}

// Frames by their progress label: the first frame, four quarters of the motion, the last frame.
constexpr std::array<const char*, 6> progress_bins = {"0", "(0,0.25]", "(0.25,0.5]", "(0.5,0.75]", "(0.75,1)", "1"};
std::size_t progress_bin(float p) {
  if (p <= 0) return 0;
  if (p >= 1) return 5;
  return p <= 0.25f ? 1 : p <= 0.5f ? 2 : p <= 0.75f ? 3 : 4;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The observations of a dataset episode: frames and detector boxes, and the ground-truth states only for a model
// that reads them (`states`); never the motions.
struct EpisodeObservations {
  TrainingVideo video;
  std::vector<Observation> obs;
  EpisodeObservations(const DatasetReader& data, std::size_t e, const SchemaMap& map, bool states = false)
      : video(episode_video(data, e, map)) {
    for (std::size_t i = 0; i < video.frames.size(); ++i)
      obs.push_back({video.frames[i], states ? &video.states[i] : nullptr, &video.boxes[i], nullptr, false});
  }
};

// Whether a reward model's stages come from ground-truth states (a victor-mpe checkpoint) rather than a classifier.
template <class Model>
constexpr bool reads_true_states =
    std::is_same_v<std::remove_cvref_t<decltype(std::declval<const Model&>().state_estimator())>, GroundTruthStates>;

// The stage, potential and motion of every frame of an episode under the task's knowledge.
template <class Model>
std::vector<StepInfo> score_episode(const Model& model, const TaskKnowledge& k, const EpisodeObservations& ep) {
  auto episode = model.begin(k);
  std::vector<StepInfo> out;
  for (const auto& o : ep.obs) out.push_back(model.step(episode, o));
  return out;
}

// How far along its stored progress range each motion is read in the task videos: per segment (a run of frames
// labelled with one motion), the nearest its progress embedding comes to the motion's text, as the fraction
// (start_b - d) / (start_b - end_b) of the stored ProgressRange, the fraction FilteredSelection's advance bar
// compares (advance_bars); 1 is as near as the videos the range was measured on end on average (the training
// videos, or the validation split's with --held-out-range). Per motion: the median and least over segments, the
// median per task, and with `advance` > 0 the share of segments reaching it. So a bar no task video meets shows
// here, before any policy is trained on it. A motion whose range is ill-posed (well_posed) is left out; the
// whole metric is null for a checkpoint without a range.
template <class Evaluator>
nlohmann::json progress_reached(const Evaluator& evaluator, const std::optional<ProgressRange>& range,
                                const std::shared_ptr<const Schema>& schema, const DatasetReader& val,
                                float advance) {
  if (!range) return nullptr;
  const SchemaMap map(*schema);
  std::vector<std::vector<double>> reached(schema->motions.size());
  std::vector<std::map<int, std::vector<double>>> reached_in(schema->motions.size());
  for (std::size_t e : val.episodes_of(EpisodeKind::task)) {
    const EpisodeObservations ep(val, e, map);
    const int task = val.episode(e).task;
    const TaskKnowledge k = decompose(schema, task_names[std::size_t(task)], ep.video.states.front());
    const auto cache = evaluator.prepare(k);
    auto ws = evaluator.make_workspace(cache, 1);
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < ep.obs.size(); ++i) {
      const int label = val.label(e, i).motion;
      const MotionId truth = label < 0 ? -1 : map.motion(Motion(label));
      // The first stage of the task whose candidates hold the labelled motion, and the motion's row there.
      StageIndex stage = 0;
      Eigen::Index row = -1;
      for (std::size_t s = 0; s < k.stages.size() && row < 0; ++s) {
        const auto& c = k.stages[s].motions;
        if (const auto it = std::find(c.begin(), c.end(), truth); it != c.end())
          stage = StageIndex(s), row = Eigen::Index(it - c.begin());
      }
      MotionEstimate est;  // every frame goes through, so a motion context sees the frames before it
      evaluator.evaluate(cache, std::span(&ep.obs[i], 1), std::span(&stage, 1), std::span(&est, 1), ws);
      if (row >= 0) {
        const auto& text = cache.stage_motions[std::size_t(stage)].row(row);
        nearest = std::min(nearest, -double(NegativeL2{}(ws.p.row(0), text)));
      }
      const bool ends = i + 1 == ep.obs.size() || val.label(e, i + 1).motion != label;
      if (!ends || row < 0) continue;
      const std::size_t b = std::size_t(truth);
      if (well_posed(*range, b)) {
        reached[b].push_back((range->start[b] - nearest) / (range->start[b] - range->end[b]));
        reached_in[b][task].push_back(reached[b].back());
      }
      nearest = std::numeric_limits<double>::infinity();
    }
  }
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t b = 0; b < reached.size(); ++b) {
    if (reached[b].empty()) continue;
    nlohmann::json per_task = nlohmann::json::object();
    for (const auto& [task, r] : reached_in[b]) per_task[std::string(task_names[std::size_t(task)])] = median(r);
    nlohmann::json m = {{"segments", reached[b].size()},
                        {"median", median(reached[b])},
                        {"min", *std::min_element(reached[b].begin(), reached[b].end())},
                        {"per_task", per_task}};
    if (advance > 0)
      m["advance_bar_met"] = double(std::count_if(reached[b].begin(), reached[b].end(),
                                                  [&](double r) { return r >= double(advance); })) /
                             double(reached[b].size());
    out[schema->motions[b]] = m;
  }
  return out;
}

// The two scores experiment's --mpe-candidates chooses an MPE by (validation.hpp), on the split's motion videos:
// each motion's value (null where it has none) and their mean (null when no motion has one).
nlohmann::json motion_video_scores(const MpeCheckpoint& learned, const Schema& schema, const DatasetReader& val) {
  const SchemaMap map(schema);
  const std::vector<TrainingVideo> videos = episode_videos(val, EpisodeKind::motion, map);
  const Matrix text = motion_text_table(schema, learned.text);
  const auto scored = [&](const auto& score) {  // a ProgressConcordance or ProgressFalls, -1 as null
    const auto value = [](double x) { return x >= 0 ? nlohmann::json(x) : nlohmann::json(); };
    nlohmann::json out = {{"mean", value(score.mean)}, {"per_motion", nlohmann::json::object()}};
    for (std::size_t b = 0; b < score.per_motion.size(); ++b)
      out["per_motion"][schema.motions[b]] = value(score.per_motion[b]);
    return out;
  };
  const ProgressScores scores = progress_scores(learned.mpe, text, videos);
  return {{"progress_concordance", scored(scores.concordance)}, {"progress_falls", scored(scores.falls)}};
}

// phi along each task video, by task (the --curves figure).
using PotentialCurves = std::vector<std::vector<std::vector<double>>>;

// One panel per task of `curves` that has a video: phi against the frame along its first videos (as many as the
// palette has colours), so a fall or a plateau shows where it is, which phi's Spearman with time only summarises.
void write_curves(const std::filesystem::path& png, const PotentialCurves& curves, const std::string& title) {
  rl::plot::Figure figure{title, {}, 3, 560, 380};
  for (std::size_t t = 0; t < curves.size(); ++t) {
    if (curves[t].empty()) continue;
    rl::plot::Chart chart{std::string(task_names[t]), "frame", "phi", {}, 0.0, {}, {}, {}, false};
    for (std::size_t v = 0; v < std::min(curves[t].size(), rl::plot::palette_size); ++v) {
      rl::plot::Series line{"video " + std::to_string(v + 1), {}, curves[t][v], {}, {}, false};
      for (std::size_t i = 0; i < line.y.size(); ++i) line.x.push_back(double(i));
      chart.series.push_back(std::move(line));
    }
    figure.charts.push_back(std::move(chart));
  }
  rl::plot::write_figure_png(png.string(), figure);
}

// Every metric of the reward model `model` built from `learned`, on the split `val`; the state metrics are null
// for a model reading ground-truth states.
// With `curves`, phi along each task video is kept there too.
template <class Model>
nlohmann::json measure(const Model& model, const MpeCheckpoint& learned, const std::shared_ptr<const Schema>& schema,
                       const DatasetReader& val, PotentialCurves* curves) {
  const SchemaMap map(*schema);
  constexpr bool true_states = reads_true_states<Model>;

  // The motion among the candidates of every stage template holding the video's motion, as the reward model
  // steps an environment through the video frame by frame (so FilteredSelection's memory counts), and the paper's
  // per-frame argmax of the motion head beside it; confidence on arbitrary videos.
  const auto& evaluator = model.evaluator();
  std::size_t motion_right = 0, per_frame_right = 0, motion_total = 0, motion_rejected = 0, arbitrary_rejected = 0,
              arbitrary_frames = 0;
  std::vector<std::size_t> right_of(schema->motions.size()), total_of(schema->motions.size());
  // Where in a motion the errors sit: by the frame's progress label, and which candidate wins instead.
  std::array<std::size_t, progress_bins.size()> right_in_bin{}, total_in_bin{};
  std::map<std::string, std::size_t> confusions;
  for (const auto kind : {EpisodeKind::motion, EpisodeKind::arbitrary}) {
    for (std::size_t e : val.episodes_of(kind)) {
      const EpisodeObservations ep(val, e, map);
      for (std::size_t t = 0; t < schema->stages.size(); ++t) {
        const auto& st = schema->stages[t];
        const auto it = std::find(st.motions.begin(), st.motions.end(), ep.video.motion);
        if (kind == EpisodeKind::motion && it == st.motions.end()) continue;
        TaskKnowledge k;
        k.schema = schema;
        k.stages.push_back({st.name, st.object, schema->default_states(), st.motions});
        const auto cache = evaluator.prepare(k);
        auto ws = evaluator.make_workspace(cache, 1);
        const StageIndex stage = 0;
        for (std::size_t i = 0; i < ep.obs.size(); ++i) {
          MotionEstimate est;
          evaluator.evaluate(cache, std::span(&ep.obs[i], 1), std::span(&stage, 1), std::span(&est, 1), ws);
          if (kind == EpisodeKind::arbitrary) {
            arbitrary_rejected += !(est.confidence > evaluator.lambda_c());
            ++arbitrary_frames;
            continue;
          }
          motion_rejected += !(est.confidence > evaluator.lambda_c());
          const MotionId predicted = st.motions[std::size_t(est.motion)];
          const bool right = predicted == ep.video.motion;
          // The paper's raw argmax (eq. motion*), before any memory or confidence gate.
          Eigen::Index best = 0;
          Matrix sim;
          NegativeL2{}.pairwise(ws.m.row(0), cache.stage_motions[0], sim);
          sim.row(0).maxCoeff(&best);
          per_frame_right += st.motions[std::size_t(best)] == ep.video.motion;
          motion_right += right;
          ++motion_total;
          right_of[std::size_t(ep.video.motion)] += right;
          ++total_of[std::size_t(ep.video.motion)];
          const std::size_t bin = progress_bin(val.label(e, i).progress);
          right_in_bin[bin] += right;
          ++total_in_bin[bin];
          if (!right)
            ++confusions[schema->motions[std::size_t(ep.video.motion)] + " -> " + schema->motions[std::size_t(predicted)]];
        }
      }
    }
  }

  // Object states of every frame of the split whose object has a box.
  std::size_t state_right = 0, state_total = 0;
  std::vector<std::size_t> state_right_of(schema->objects.size()), state_total_of(schema->objects.size());
  // Frame by frame, as the reward model steps an environment, so the estimator's memory of the episode counts.
  // Ground-truth states have nothing to measure.
  for (std::size_t e = 0; e < val.episode_count() && !true_states; ++e) {
    const EpisodeObservations ep(val, e, map);
    auto states_ws = model.state_estimator().make_workspace(*schema, 1);
    std::vector<ObjectStates> out(ep.obs.size());
    for (std::size_t i = 0; i < ep.obs.size(); ++i)
      model.state_estimator().estimate(std::span(&ep.obs[i], 1), std::span(&out[i], 1), states_ws);
    for (std::size_t i = 0; i < out.size(); ++i)
      for (std::size_t c = 0; c < out[i].size(); ++c) {
        const bool right = out[i][c] == ep.video.states[i][c];
        state_right += right;
        ++state_total;
        state_right_of[c] += right;
        ++state_total_of[c];
      }
  }

  // phi against time on successful task videos, and the motion the whole reward model reports along them
  // (frames whose detected stage holds the labelled motion); stage advances on misordered videos.
  std::vector<double> rho;
  std::size_t in_task_right = 0, in_task_total = 0;
  nlohmann::json per_task = nlohmann::json::object();
  std::vector<std::vector<double>> task_rho(task_names.size());
  for (std::size_t e : val.episodes_of(EpisodeKind::task)) {
    const EpisodeObservations ep(val, e, map, true_states);
    const int task = val.episode(e).task;
    const TaskKnowledge k = decompose(schema, task_names[std::size_t(task)], ep.video.states.front());
    std::vector<double> phi;
    const auto steps = score_episode(model, k, ep);
    for (std::size_t i = 0; i < steps.size(); ++i) {
      phi.push_back(steps[i].potential);
      const int label = val.label(e, i).motion;
      if (label < 0 || steps[i].stage >= StageIndex(k.stage_count())) continue;
      const auto& candidates = k.stages[std::size_t(steps[i].stage)].motions;
      const MotionId truth = map.motion(Motion(label));
      if (std::find(candidates.begin(), candidates.end(), truth) == candidates.end()) continue;
      in_task_right += candidates[std::size_t(steps[i].motion)] == truth;
      ++in_task_total;
    }
    rho.push_back(spearman_with_time(phi));
    task_rho[std::size_t(task)].push_back(rho.back());
    if (curves) (*curves)[std::size_t(task)].push_back(std::move(phi));
  }
  for (std::size_t t = 0; t < task_names.size(); ++t)
    if (!task_rho[t].empty()) per_task[std::string(task_names[t])] = median(task_rho[t]);
  std::size_t advanced = 0, misordered = 0;
  for (std::size_t e : val.episodes_of(EpisodeKind::misordered)) {
    const EpisodeObservations ep(val, e, map, true_states);
    const TaskKnowledge k = decompose(schema, task_names[std::size_t(val.episode(e).task)], ep.video.states.front());
    const auto steps = score_episode(model, k, ep);
    const StageIndex first = steps.front().stage;
    advanced += std::any_of(steps.begin(), steps.end(), [&](const StepInfo& s) { return s.stage > first; });
    ++misordered;
  }

  nlohmann::json per_motion = nlohmann::json::object();
  for (std::size_t m = 0; m < total_of.size(); ++m)
    if (total_of[m]) per_motion[schema->motions[m]] = double(right_of[m]) / double(total_of[m]);
  nlohmann::json per_bin = nlohmann::json::object();
  for (std::size_t b = 0; b < progress_bins.size(); ++b)
    if (total_in_bin[b])
      per_bin[progress_bins[b]] = {{"accuracy", double(right_in_bin[b]) / double(total_in_bin[b])}, {"frames", total_in_bin[b]}};
  std::vector<std::pair<std::string, std::size_t>> confused(confusions.begin(), confusions.end());
  std::stable_sort(confused.begin(), confused.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  nlohmann::json top_confusions = nlohmann::json::array();
  for (std::size_t c = 0; c < std::min<std::size_t>(confused.size(), 12); ++c)
    top_confusions.push_back({{"true", confused[c].first.substr(0, confused[c].first.find(" -> "))},
                              {"predicted", confused[c].first.substr(confused[c].first.find(" -> ") + 4)},
                              {"frames", confused[c].second}});
  nlohmann::json per_object = true_states ? nlohmann::json() : nlohmann::json::object();
  for (std::size_t c = 0; c < state_total_of.size(); ++c)
    if (state_total_of[c]) per_object[schema->objects[c].name] = double(state_right_of[c]) / double(state_total_of[c]);
  nlohmann::json range = nullptr;  // null for a checkpoint older than the stored range
  if (learned.progress_range) {
    range = nlohmann::json::object();
    for (std::size_t b = 0; b < schema->motions.size(); ++b)
      range[schema->motions[b]] = {{"start", learned.progress_range->start[b]},
                                   {"end", learned.progress_range->end[b]},
                                   {"videos", learned.progress_range->videos[b]}};
  }
  return {
      {"motion_accuracy", motion_total ? double(motion_right) / double(motion_total) : 0.0},
      {"motion_accuracy_per_frame", motion_total ? double(per_frame_right) / double(motion_total) : 0.0},
      {"motion_frames", motion_total},
      {"motion_accuracy_in_tasks", in_task_total ? double(in_task_right) / double(in_task_total) : 0.0},
      {"motion_frames_in_tasks", in_task_total},
      {"motion_accuracy_per_motion", per_motion},
      {"motion_accuracy_per_progress", per_bin},
      {"motion_confusions", top_confusions},
      {"arbitrary_rejection", arbitrary_frames ? double(arbitrary_rejected) / double(arbitrary_frames) : 0.0},
      {"motion_rejection", motion_total ? double(motion_rejected) / double(motion_total) : 0.0},
      {"states", true_states ? "ground-truth" : "classifier"},
      {"state_accuracy",
       true_states ? nlohmann::json() : nlohmann::json(state_total ? double(state_right) / double(state_total) : 0.0)},
      {"state_predictions", state_total},
      {"state_accuracy_per_object", per_object},
      {"potential_spearman_median", median(rho)},
      {"potential_spearman_min", rho.empty() ? 0.0 : *std::min_element(rho.begin(), rho.end())},
      {"potential_spearman_per_task", per_task},
      {"task_videos", rho.size()},
      {"misordered_stage_advances", advanced},
      {"misordered_videos", misordered},
      {"context_lag", learned.mpe.context_lag()},
      {"progress_context", learned.mpe.progress_sees_context()},
      {"stickiness", learned.selection.stickiness},
      {"in_order", learned.selection.in_order},
      {"advance_progress", learned.advance_progress},
      {"lapse_progress", learned.lapse_progress},
      {"lambda_c", learned.lambda_c},
      {"lambda_m", learned.lambda_m},
      {"progress_range", range},
      {"progress_reached_in_tasks",
       progress_reached(evaluator, learned.progress_range, schema, val, learned.advance_progress)},
      {"motion_videos", motion_video_scores(learned, *schema, val)}};
}

// A victor-mpe checkpoint's reward model: stages from the observations' ground-truth states, as experiment's.
template <class Progress>
auto true_state_model(const MpeCheckpoint& learned, Progress progress) {
  return RewardModel<GroundTruthStates, ExactMatch, LearnedEvaluatorWith<Progress>, Hierarchical>(
      GroundTruthStates{}, ExactMatch{}, learned.evaluator(std::move(progress)));
}

// The MPE reads frames of one size only (its encoder would resample others into nonsense): the dataset's must be it.
void check_frames(const DatasetReader& val, const MpeCheckpoint& learned, const std::filesystem::path& data,
                  const std::filesystem::path& model) {
  const ConvEncoderConfig& e = learned.mpe.encoder().config();
  if (val.width() != e.input || val.height() != e.height())
    throw format_error("dataset '" + data.string() + "': frames are " + std::to_string(val.width()) + "x" +
                       std::to_string(val.height()) + ", but the MPE of '" + model.string() + "' reads " +
                       frame_size(e) + " frames (make-dataset --size " +
                       std::to_string(e.input) + " --views " + std::to_string(e.height() / e.input) + ")");
}

int run(const std::vector<std::string>& argv) {
  const cli::Args args(argv,
                       {"--data", "--model", "--split", "--states", "--curves", "--hold-margin", "--stickiness",
                        "--lambda-c",
                        "--calibrated-progress", "--advance-progress", "--lapse-progress"},
                       {"--in-order-motions"});
  const std::filesystem::path data_dir = args.required("--data"), model_path = args.required("--model");
  const std::string split = args.get("--split").value_or("validation");
  if (split != "validation" && split != "train")
    throw cli::usage_error("option --split expects validation or train, got \"" + split + "\"");
  const auto schema = schemas::paper_sim();
  const auto file = safetensors::open(model_path);
  const std::string format = checkpoint_format(file);
  if (format != "victor-learned-reward" && format != "victor-mpe")
    throw format_error("checkpoint '" + model_path.string() + "': " +
                       format_mismatch(format,
                                       "\"victor-learned-reward\" (train-reward) or \"victor-mpe\" (experiment)"));
  const bool mpe_only = format == "victor-mpe";
  // The stages from the model's state classifier, or from the dataset's ground-truth states, as experiment's are
  // (so a learned reward's loss to its classifier shows); an MPE alone has only the second.
  const std::string states = args.get("--states").value_or(mpe_only ? "ground-truth" : "classifier");
  if (states != "classifier" && states != "ground-truth")
    throw cli::usage_error("option --states expects classifier or ground-truth, got \"" + states + "\"");
  const auto no_classifier = [&](const std::string& option) {
    return cli::usage_error(option + ": '" + model_path.string() + "' is an MPE alone (a victor-mpe checkpoint), " +
                            "whose stages come from the dataset's ground-truth states; it has no state classifier");
  };
  if (mpe_only && states == "classifier") throw no_classifier("--states classifier");
  if (states == "ground-truth" && args.get("--hold-margin"))
    throw mpe_only ? no_classifier("--hold-margin")
                   : cli::usage_error("--hold-margin: the stages come from ground-truth states "
                                      "(--states ground-truth)");
  std::optional<LearnedReward> reward;
  std::optional<MpeCheckpoint> alone;
  if (mpe_only)
    alone = MpeCheckpoint::load(file, model_path, *schema);
  else
    reward = LearnedReward::load(file, model_path, *schema);
  MpeCheckpoint& learned = mpe_only ? *alone : *reward;
  if (reward && args.get("--hold-margin"))
    reward->hold_margins.assign(reward->hold_margins.size(), args.number<float>("--hold-margin", 0.f, 0.f, 1e6f));
  learned.selection.stickiness = args.number<float>("--stickiness", learned.selection.stickiness, 0.f, 0.999f);
  learned.lambda_c = args.number<float>("--lambda-c", learned.lambda_c, 0.f, 1.f);
  learned.selection.in_order = args.flag("--in-order-motions");
  learned.advance_progress = cli::advance_progress_option(args, learned.selection.in_order);
  learned.lapse_progress = cli::lapse_progress_option(args, learned.advance_progress);
  const DatasetReader val(data_dir, split == "train" ? Split::train : Split::validation);
  check_frames(val, learned, data_dir, model_path);
  // 0: the paper's WellPosedProgress{lambda_m}; in (0, 1]: each motion read on its own range, this at its mean end.
  const double calibrated = args.number("--calibrated-progress", 0.0, 0.0, 1.0);
  const auto curves_png = args.get("--curves");
  if (curves_png) {  // refused before the measurement rather than after it
    const auto folder = std::filesystem::path(*curves_png).parent_path();
    if (!folder.empty() && !std::filesystem::is_directory(folder))
      throw io_error("--curves " + *curves_png + ": no folder '" + folder.string() + "' to write it in");
    if (val.episodes_of(EpisodeKind::task).empty())
      throw format_error("--curves " + *curves_png + ": the " + split + " split of '" + data_dir.string() +
                         "' has no task videos to draw");
  }
  PotentialCurves curves(task_names.size());
  PotentialCurves* drawn = curves_png ? &curves : nullptr;
  const auto measured = [&](auto compose) {
    return calibrated > 0
               ? measure(compose(learned.calibrated_progress(float(calibrated))), learned, schema, val, drawn)
               : measure(compose(WellPosedProgress{learned.lambda_m}), learned, schema, val, drawn);
  };
  nlohmann::json result;
  if (states == "classifier") {
    result = measured([&](auto progress) { return reward->reward_model(std::move(progress)); });
    result["state_hold_margins"] = reward->hold_margins;
  } else {
    result = measured([&](auto progress) { return true_state_model(learned, std::move(progress)); });
    result["state_hold_margins"] = nullptr;
  }
  if (mpe_only) result["provenance"] = read_provenance(file, model_path);
  result["calibrated_progress"] = calibrated;
  result["split"] = split;
  if (curves_png)
    write_curves(*curves_png, curves,
                 "phi along the " + split + " task videos of " + data_dir.filename().string() + ": " +
                     model_path.filename().string() + " (" + states + " states)");
  std::printf("%s\n", result.dump().c_str());
  return 0;
}

}  // namespace
}  // namespace victor::toyworld

VICTOR_TOYWORLD_COMMAND(eval_reward, {"eval-reward",
                                      "measure a trained reward model or MPE on the validation split (JSON)",
                                      "--data DIR --model MODEL.safetensors|victor_mpe.safetensors "
                                      "[--split validation|train] [--states classifier|ground-truth] "
                                      "[--curves PHI.png] [--hold-margin M] "
                                      "[--stickiness S] [--lambda-c C] "
                                      "[--in-order-motions [--advance-progress P [--lapse-progress L]]] "
                                      "[--calibrated-progress X]",
                                      victor::toyworld::run});
