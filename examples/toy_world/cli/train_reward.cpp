// victor-toyworld train-reward: trains the Motion Progress Evaluator (§4.3) and the object-state classifier
// (§4.2) on the dataset's motion-level and arbitrary-movement training videos, and saves both in one file.
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "learned_reward.hpp"
#include "render.hpp"

namespace victor::toyworld {
namespace {

// What an MPE's encoder reads, for a refusal: "48x96 frames with keypoints".
std::string encoder_reading(const ConvEncoderConfig& e) {
  return frame_size(e) + " frames " +
         (e.keypoints ? "with" : "without") + " keypoints";
}

int run(const std::vector<std::string>& argv) {
  const cli::Args args(argv, {"--data", "--out", "--steps", "--state-steps", "--seed", "--resume", "--lr", "--context-lag",
                        "--anchor", "--progress-contrast", "--neighbour-negatives"},
                       {"--no-tcn", "--no-mcn", "--no-lfcn", "--anchor-to-go", "--anchor-elapsed",
                        "--motion-context-only", "--keypoints", "--held-out-range"});
  const std::filesystem::path data_dir = args.required("--data"), out = args.required("--out");
  LearnedRewardSettings s;
  s.mpe.steps = args.number<long>("--steps", s.mpe.steps, 1, 10'000'000);
  s.state_train.steps = args.number<long>("--state-steps", s.state_train.steps, 0, 10'000'000);
  s.mpe.seed = s.state_train.seed = args.number<std::uint64_t>("--seed", 0, 0, ~std::uint64_t(0));
  s.mpe.adam.lr = args.number<double>("--lr", s.mpe.adam.lr, 1e-7, 1.0);
  cli::motion_context_options(args, s.heads);
  if (args.flag("--no-tcn")) s.mpe.weights.tcn = 0;
  if (args.flag("--no-mcn")) s.mpe.weights.mcn = 0;
  if (args.flag("--no-lfcn")) s.mpe.weights.lfcn = 0;
  cli::anchor_options(args, s.mpe);
  s.mpe.weights.progress_contrast =
      args.number<double>("--progress-contrast", s.mpe.weights.progress_contrast, 0, 1000);
  s.mpe.neighbour_negatives = args.number<double>("--neighbour-negatives", s.mpe.neighbour_negatives, 0, 1);

  const auto schema = schemas::paper_sim();
  const SchemaMap map(*schema);
  const DatasetReader train(data_dir, Split::train);
  // The MPE reads frames at the dataset's size (make-dataset --size and --views, as experiment's --frame-size and
  // --views): its encoder resamples any other size, so a larger render read at 64 would gain nothing.
  const int width = train.width(), views = train.height() / width;  // the reader refuses widths under 8
  if (width < smallest_mpe_frame || width > largest_mpe_frame || views < 1 || views > Renderer::max_views ||
      train.height() != views * width)
    throw format_error("dataset '" + data_dir.string() + "': frames are " + std::to_string(width) + "x" +
                       std::to_string(train.height()) + ", but the MPE trains at the dataset's frame size, " +
                       "which must be from " + std::to_string(smallest_mpe_frame) + " to " +
                       std::to_string(largest_mpe_frame) + " pixels wide and 1 or " +
                       std::to_string(Renderer::max_views) +
                       " views of that size high (make-dataset --size N --views V)");
  s.encoder.input = width;
  s.encoder.input_height = views > 1 ? train.height() : 0;
  s.encoder.keypoints = args.flag("--keypoints");

  const auto resume = args.get("--resume");
  nn::Rng rng(s.mpe.seed * 7919 + 1);
  LearnedReward model =
      resume ? LearnedReward::load(*resume, *schema)
             : LearnedReward{{s.text, LearnedMpe(ConvEncoder<float>(s.encoder, rng), s.text.dim(), s.heads, rng)},
                             StateClassifier<float>(*schema, s.text, s.states, rng),
                             std::vector<float>(schema->objects.size(), s.state_hold_margin)};
  if (const ConvEncoderConfig& e = model.mpe.encoder().config();  // refused before the videos are read
      resume && (e.input != s.encoder.input || e.height() != s.encoder.height() || e.keypoints != s.encoder.keypoints))
    throw cli::usage_error("--resume " + *resume + ": its MPE reads " + encoder_reading(e) + ", but dataset '" +
                           data_dir.string() + "' with these options needs " + encoder_reading(s.encoder));
  const auto motion = episode_videos(train, EpisodeKind::motion, map);
  const auto arbitrary = episode_videos(train, EpisodeKind::arbitrary, map);
  if (motion.empty()) throw format_error("dataset '" + data_dir.string() + "': no motion videos in the train split");
  // --held-out-range: the stored range (which eval-reward's bars and --calibrated-progress read) is measured on
  // the validation split's motion videos, which the MPE fits less closely than its own (MpeSettings::held_out_range).
  const bool held_out_range = args.flag("--held-out-range");
  std::optional<DatasetReader> validation;  // the held-out videos' frames are views into its mapping
  std::vector<TrainingVideo> held_out;
  if (held_out_range) {
    held_out = episode_videos(validation.emplace(data_dir, Split::validation), EpisodeKind::motion, map);
    if (held_out.empty())
      throw format_error("dataset '" + data_dir.string() +
                         "': --held-out-range needs motion videos in the validation split, found none");
  }
  const auto start = std::chrono::steady_clock::now();

  const Matrix text = motion_text_table(*schema, model.text);
  MpeTrainer<LearnedMpe> trainer(model.mpe, text, s.mpe, stage_rivals(*schema), stage_neighbours(*schema));
  if (resume) {
    trainer.load_state(safetensors::open(*resume), "mpe.");
    std::fprintf(stderr, "resuming from step %ld of %ld\n", trainer.step_count(), s.mpe.steps);
  }
  trainer.train(motion, arbitrary, nn::ProgressBar(s.mpe.steps, "mpe"));
  model.progress_range = measure_progress_range(model.mpe, text, std::span<const TrainingVideo>(motion));
  model.lambda_m = choose_lambda_m(*model.progress_range);  // from the training range either way
  if (held_out_range)
    model.progress_range = measure_progress_range(model.mpe, text, std::span<const TrainingVideo>(held_out));
  const double mpe_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::vector<TrainingVideo> all = motion;
  all.insert(all.end(), arbitrary.begin(), arbitrary.end());
  const auto samples = state_samples(all);
  if (!resume) {
    train_state_classifier(model.states, std::span<const StateSample>(samples), s.state_train,
                           nn::ProgressBar(s.state_train.steps, "states"));
    model.hold_margins = tune_hold_margins(model.states, std::span<const TrainingVideo>(all),
                                           std::span<const float>(s.hold_margin_candidates));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  model.save(out, &trainer);
  std::printf("{\"out\": \"%s\", \"mpe_steps\": %ld, \"motion_videos\": %zu, \"arbitrary_videos\": %zu, "
              "\"state_samples\": %zu, \"state_hold_margins\": %s, \"lambda_m\": %.6g, \"mpe_seconds\": %.1f, \"seconds\": %.1f}\n",
              out.string().c_str(), trainer.step_count(), motion.size(), arbitrary.size(), samples.size(),
              nlohmann::json(model.hold_margins).dump().c_str(), double(model.lambda_m), mpe_seconds, seconds);
  return 0;
}

}  // namespace
}  // namespace victor::toyworld

VICTOR_TOYWORLD_COMMAND(train_reward, {"train-reward", "train the MPE and the object-state classifier on motion videos",
                                       "--data DIR --out MODEL.safetensors [--steps N] [--state-steps N] [--seed S] "
                                       "[--lr LR] [--context-lag K [--motion-context-only]] "
                                       "[--anchor W [--anchor-to-go | --anchor-elapsed]] [--progress-contrast W] "
                                       "[--neighbour-negatives Q] [--keypoints] [--held-out-range] "
                                       "[--resume MODEL.safetensors] "
                                       "[--no-tcn] [--no-mcn] [--no-lfcn]",
                                       victor::toyworld::run});
