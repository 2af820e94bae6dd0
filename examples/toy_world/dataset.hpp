// Reader of the toy world's video datasets (format: DATASET.md): one binary file per split holding
// raw RGB frames, an episode table and per-frame labels, memory-mapped and validated on open.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "render.hpp"
#include "victor/error.hpp"
#include "victor/image.hpp"
#include "vocabulary.hpp"
#include "world.hpp"

namespace victor::toyworld {

inline constexpr char dataset_magic[8] = {'V', 'T', 'O', 'Y', 'W', 'R', 'L', 'D'};
inline constexpr std::uint32_t dataset_version = 1;
inline constexpr std::size_t dataset_header_bytes = 64, episode_record_bytes = 32, label_record_bytes = 188;

// motion: one motion's demonstration; arbitrary: random movement that achieves nothing (the l^n
// negatives of L_mcn, §4.3); task: a whole task by the composed expert; misordered: a later stage of
// a task performed first (Appendix B.1).
enum class EpisodeKind : std::uint8_t { motion = 0, arbitrary = 1, task = 2, misordered = 3 };
inline constexpr std::array<std::string_view, 4> episode_kind_names = {"motion", "arbitrary", "task", "misordered"};

enum class Split { train, validation };
inline std::string_view split_name(Split s) { return s == Split::train ? "train" : "validation"; }
inline std::filesystem::path split_path(const std::filesystem::path& dir, Split s) {
  return dir / (std::string(split_name(s)) + ".bin");
}

struct EpisodeInfo {
  EpisodeKind kind = EpisodeKind::motion;
  int motion = -1;  // kind motion: the motion (index into motion_descriptions); else -1
  int task = -1;    // kind task or misordered: the task (index into task_names); else -1
  int stage = -1;   // kind misordered: the stage performed out of order; else -1
  std::uint64_t first_frame = 0;
  std::uint32_t frame_count = 0;
  std::uint32_t source_steps = 0;  // commands in the recorded rollout (task videos are subsampled)
};

struct FrameLabel {
  int motion = -1;       // the motion being performed (index into motion_descriptions); -1: arbitrary movement
  float progress = 0;    // fraction of that motion done, in [0, 1]
  std::uint32_t step = 0;  // index of the frame in its rollout (frame 0 = before the first command)
  WorldStates states;    // every object's state (indices into state_descriptions)
  GroundTruthBoxes boxes;  // every object's box in pixels, with its visibility
  std::array<float, sv::size> state_vector{};  // World::state_vector at this frame
};

class DatasetReader {
 public:
  // Maps and validates the whole file; throws victor::io_error if it cannot be opened and
  // victor::format_error naming the file and the field if it breaks the format.
  explicit DatasetReader(const std::filesystem::path& file);
  DatasetReader(const std::filesystem::path& dir, Split split) : DatasetReader(split_path(dir, split)) {}
  ~DatasetReader();
  DatasetReader(DatasetReader&& other) noexcept;
  DatasetReader& operator=(DatasetReader&& other) noexcept;
  DatasetReader(const DatasetReader&) = delete;
  DatasetReader& operator=(const DatasetReader&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t episode_count() const { return episodes_.size(); }
  std::size_t frame_count() const { return frame_count_; }

  const EpisodeInfo& episode(std::size_t e) const;
  std::span<const EpisodeInfo> episodes() const { return episodes_; }
  std::vector<std::size_t> episodes_of(EpisodeKind kind) const;  // indices, in file order
  std::vector<std::size_t> motion_episodes(Motion m) const;      // kind motion, that motion

  // Frames are views into the mapping, valid while the reader lives.
  ImageView frame(std::size_t global_frame) const;
  ImageView frame(std::size_t e, std::size_t i) const { return frame(global_index(e, i)); }
  FrameLabel label(std::size_t global_frame) const;
  FrameLabel label(std::size_t e, std::size_t i) const { return label(global_index(e, i)); }

 private:
  std::size_t global_index(std::size_t e, std::size_t i) const;
  void unmap();

  std::string name_;
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  int width_ = 0, height_ = 0;
  std::size_t frame_bytes_ = 0, frame_count_ = 0;
  const std::uint8_t* labels_ = nullptr;
  std::vector<EpisodeInfo> episodes_;
};

}  // namespace victor::toyworld
