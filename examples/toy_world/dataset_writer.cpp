// The dataset writer (see dataset_writer.hpp and DATASET.md).
#include "dataset_writer.hpp"

#include <array>
#include <fstream>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "dataset.hpp"
#include "dataset_records.hpp"
#include "experts.hpp"
#include "render.hpp"
#include "victor/error.hpp"

namespace victor::toyworld {

namespace {

// One split file being written: frames stream to disk, the episode table and labels follow at the end.
class SplitWriter {
 public:
  SplitWriter(const std::filesystem::path& path, const DatasetConfig& c)
      : path_(path), renderer_(c.size, c.size, c.views), out_(path, std::ios::binary) {
    if (!out_) throw io_error("dataset \"" + path.string() + "\": cannot write");
    out_.rdbuf()->pubsetbuf(buffer_.data(), std::streamsize(buffer_.size()));
    std::array<std::uint8_t, dataset_header_bytes> blank{};
    out_.write(reinterpret_cast<const char*>(blank.data()), blank.size());
    pixels_.resize(renderer_.frame_bytes());
  }

  void add(EpisodeInfo info, const Rollout& r, std::span<const std::size_t> keep) {
    info.first_frame = frames_;
    info.frame_count = std::uint32_t(keep.size());
    info.source_steps = std::uint32_t(r.frames.size() - 1);
    for (std::size_t k : keep) {
      const World& w = r.frames[k];
      renderer_.render(w, pixels_);
      out_.write(reinterpret_cast<const char*>(pixels_.data()), std::streamsize(pixels_.size()));
      FrameLabel l;
      l.motion = r.motion[k];
      l.progress = r.progress[k];
      l.step = std::uint32_t(k);
      l.states = w.states();
      l.boxes = renderer_.boxes(w);
      w.state_vector(l.state_vector);
      const std::size_t at = labels_.size();
      labels_.resize(at + label_record_bytes);
      records::write_label(l, labels_.data() + at);
    }
    frames_ += keep.size();
    episodes_.push_back(info);
  }

  std::uintmax_t finish() {
    std::vector<std::uint8_t> table(episodes_.size() * episode_record_bytes);
    for (std::size_t e = 0; e < episodes_.size(); ++e) records::write_episode(episodes_[e], table.data() + e * episode_record_bytes);
    out_.write(reinterpret_cast<const char*>(table.data()), std::streamsize(table.size()));
    out_.write(reinterpret_cast<const char*>(labels_.data()), std::streamsize(labels_.size()));
    records::Header h;
    h.width = std::uint32_t(renderer_.width());
    h.height = std::uint32_t(renderer_.height());
    h.vocabulary = vocabulary_hash();
    h.episodes = episodes_.size();
    h.frames = frames_;
    std::array<std::uint8_t, dataset_header_bytes> header{};
    records::write_header(h, header.data());
    out_.seekp(0);
    out_.write(reinterpret_cast<const char*>(header.data()), header.size());
    out_.close();
    if (!out_) throw io_error("dataset \"" + path_.string() + "\": write failed (disk full?)");
    return std::filesystem::file_size(path_);
  }

  std::size_t episodes() const { return episodes_.size(); }
  std::size_t frames() const { return frames_; }

 private:
  std::filesystem::path path_;
  Renderer renderer_;
  std::array<char, 1 << 20> buffer_{};
  std::ofstream out_;
  std::vector<std::uint8_t> pixels_;
  std::vector<std::uint8_t> labels_;
  std::vector<EpisodeInfo> episodes_;
  std::size_t frames_ = 0;
};

std::vector<std::size_t> every_frame(std::size_t n) {
  std::vector<std::size_t> k(n);
  for (std::size_t i = 0; i < n; ++i) k[i] = i;
  return k;
}
std::vector<std::size_t> evenly(std::size_t n, std::size_t at_most) {
  if (n <= at_most) return every_frame(n);
  std::vector<std::size_t> k(at_most);
  for (std::size_t i = 0; i < at_most; ++i) k[i] = (i * (n - 1) + (at_most - 1) / 2) / (at_most - 1);
  return k;
}

void check(const DatasetConfig& c) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw parse_error("make-dataset: " + what);
  };
  need(c.per_motion >= 0 && c.per_task >= 0 && c.per_misordered >= 0 && c.arbitrary >= -1, "counts must be >= 0");
  need(c.size >= 8 && c.size <= 1024, "--size must be in 8..1024");
  need(c.views >= 1 && c.views <= Renderer::max_views, "--views must be 1 or " + std::to_string(Renderer::max_views));
  need(c.task_frames >= 2, "task_frames must be >= 2");
  need(c.validation_every >= 2, "validation_every must be >= 2");
}

}  // namespace

DatasetSummary make_dataset(const DatasetConfig& config, const std::filesystem::path& dir,
                            const std::function<void(std::size_t, std::size_t)>& progress) {
  check(config);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw io_error("dataset directory \"" + dir.string() + "\": " + ec.message());
  const int arbitrary = config.arbitrary < 0 ? 2 * config.per_motion : config.arbitrary;
  const auto cases = misordered_cases();
  const std::size_t total = std::size_t(config.per_motion) * motion_count + arbitrary +
                            std::size_t(config.per_task) * task_count + std::size_t(config.per_misordered) * cases.size();

  std::array<std::unique_ptr<SplitWriter>, 2> split;
  split[0] = std::make_unique<SplitWriter>(split_path(dir, Split::train), config);
  split[1] = std::make_unique<SplitWriter>(split_path(dir, Split::validation), config);
  auto target = [&](int i) -> SplitWriter& { return *split[i % config.validation_every == config.validation_every - 1]; };
  std::size_t done = 0;
  auto tick = [&] {
    if (progress) progress(++done, total);
  };
  // Every episode has its own seed derived from (seed, group, index): a group's episodes do not
  // depend on the other groups' counts.
  auto seed_of = [&](std::uint64_t group, int i) { return Rng::derive(Rng::derive(config.seed, group), std::uint64_t(i)); };

  nlohmann::ordered_json motions = nlohmann::ordered_json::array(), tasks_json = nlohmann::ordered_json::array();
  std::array<std::array<int, 2>, motion_count> motion_counts{};
  for (int m = 0; m < motion_count; ++m) {
    for (int i = 0; i < config.per_motion; ++i) {
      // Retry with a new seed the rare start that is already at the goal (too short to be a video).
      for (std::uint64_t attempt = 0;; ++attempt) {
        const std::uint64_t s = seed_of(100 + m, i) + attempt * 0x9e3779b97f4a7c15ull;
        const World start = random_start(Motion(m), s);
        const Rollout r = run_motion(start, Motion(m), Rng::derive(s, 1));
        if (!r.success || r.frames.size() < 4) continue;
        EpisodeInfo info;
        info.kind = EpisodeKind::motion;
        info.motion = m;
        target(i).add(info, r, every_frame(r.frames.size()));
        ++motion_counts[m][i % config.validation_every == config.validation_every - 1];
        break;
      }
      tick();
    }
  }
  std::array<int, 2> arbitrary_counts{};
  for (int i = 0; i < arbitrary; ++i) {
    const std::uint64_t s = seed_of(200, i);
    const Rollout r = run_arbitrary(s, 10 + int(Rng(s).below(15)));
    target(i).add({EpisodeKind::arbitrary}, r, every_frame(r.frames.size()));
    ++arbitrary_counts[i % config.validation_every == config.validation_every - 1];
    tick();
  }
  std::array<std::array<int, 2>, task_count> task_counts{};
  for (int t = 0; t < task_count; ++t) {
    for (int i = 0; i < config.per_task; ++i) {
      for (std::uint64_t attempt = 0;; ++attempt) {
        const Rollout r = run_task(t, seed_of(300 + t, i) + attempt * 0x9e3779b97f4a7c15ull);
        if (!r.success) continue;
        EpisodeInfo info;
        info.kind = EpisodeKind::task;
        info.task = t;
        target(i).add(info, r, evenly(r.frames.size(), std::size_t(config.task_frames)));
        ++task_counts[t][i % config.validation_every == config.validation_every - 1];
        break;
      }
      tick();
    }
  }
  nlohmann::ordered_json misordered = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < cases.size(); ++c) {
    std::array<int, 2> counts{};
    for (int i = 0; i < config.per_misordered; ++i) {
      for (std::uint64_t attempt = 0;; ++attempt) {
        const Rollout r = run_misordered(cases[c], seed_of(400 + c, i) + attempt * 0x9e3779b97f4a7c15ull);
        if (!r.success) continue;
        EpisodeInfo info;
        info.kind = EpisodeKind::misordered;
        info.task = cases[c].task;
        info.stage = cases[c].stage;
        target(i).add(info, r, evenly(r.frames.size(), std::size_t(config.task_frames)));
        ++counts[i % config.validation_every == config.validation_every - 1];
        break;
      }
      tick();
    }
    nlohmann::ordered_json ms = nlohmann::ordered_json::array();
    for (Motion m : cases[c].motions) ms.push_back(description(m));
    misordered.push_back({{"task", task_names[cases[c].task]}, {"stage", cases[c].stage},
                          {"stage_name", task(cases[c].task).stages[cases[c].stage].name}, {"motions", ms},
                          {"episodes", {{"train", counts[0]}, {"validation", counts[1]}}}});
  }

  DatasetSummary summary;
  for (int s = 0; s < 2; ++s) {
    summary.episodes[s] = split[s]->episodes();
    summary.frames[s] = split[s]->frames();
    summary.bytes[s] = split[s]->finish();
  }

  for (int m = 0; m < motion_count; ++m)
    motions.push_back({{"name", description(Motion(m))}, {"object", name(object_of(Motion(m)))},
                       {"episodes", {{"train", motion_counts[m][0]}, {"validation", motion_counts[m][1]}}}});
  for (int t = 0; t < task_count; ++t) {
    const auto& spec = task(t);
    nlohmann::ordered_json initial, stages = nlohmann::ordered_json::array();
    for (int o = 0; o < object_count; ++o) initial[std::string(object_names[o])] = state_description(Object(o), spec.initial.s[o]);
    for (const auto& st : spec.stages) {
      nlohmann::ordered_json ms = nlohmann::ordered_json::array();
      for (Motion m : st.motions) ms.push_back(description(m));
      stages.push_back({{"name", st.name}, {"motions", ms}});
    }
    tasks_json.push_back({{"name", spec.name}, {"initial", initial}, {"stages", stages},
                          {"episodes", {{"train", task_counts[t][0]}, {"validation", task_counts[t][1]}}}});
  }
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  for (int o = 0; o < object_count; ++o) {
    nlohmann::ordered_json states = nlohmann::ordered_json::array();
    for (int s = 0; s < state_counts[o]; ++s) states.push_back(state_description(Object(o), s));
    objects.push_back({{"name", object_names[o]}, {"states", states}});
  }
  nlohmann::ordered_json splits;
  for (int s = 0; s < 2; ++s)
    splits[std::string(split_name(Split(s)))] = {{"file", split_path({}, Split(s)).string()},
                                                 {"episodes", summary.episodes[s]},
                                                 {"frames", summary.frames[s]},
                                                 {"bytes", summary.bytes[s]}};
  const nlohmann::ordered_json manifest = {
      {"format", "victor-toyworld-dataset"},
      {"format_version", dataset_version},
      {"image",
       {{"width", config.size}, {"height", config.views * config.size}, {"channels", 3}, {"views", config.views}}},
      {"seed", config.seed},
      {"split_rule", "episode i of each group (motion, task, misordered case, arbitrary) is validation when i % " +
                         std::to_string(config.validation_every) + " == " + std::to_string(config.validation_every - 1)},
      {"task_frames", config.task_frames},
      {"episode_kinds", episode_kind_names},
      {"objects", objects},
      {"arbitrary_movement", {{"name", arbitrary_movement}, {"episodes", {{"train", arbitrary_counts[0]}, {"validation", arbitrary_counts[1]}}}}},
      {"motions", motions},
      {"tasks", tasks_json},
      {"misordered", misordered},
      {"splits", splits},
  };
  std::ofstream m(dir / "manifest.json");
  m << manifest.dump(2) << "\n";
  if (!m) throw io_error("dataset \"" + (dir / "manifest.json").string() + "\": cannot write");
  return summary;
}

}  // namespace victor::toyworld
