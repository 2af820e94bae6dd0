// Generation of the toy world's datasets (make-dataset): motion-level videos, arbitrary-movement
// videos, full-length task videos and misordered videos, split by episode, with a JSON manifest.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace victor::toyworld {

struct DatasetConfig {
  int per_motion = 150;      // motion videos per motion (the paper's 150, Appendix D)
  int per_task = 150;        // full-length task videos per task
  int arbitrary = -1;        // arbitrary-movement videos; -1: twice per_motion
  int per_misordered = 20;   // videos per misordered case (task, stage)
  int size = 64;             // each camera view is size x size
  int views = 1;             // camera views per frame, stacked (Renderer): frames are size x views*size
  int task_frames = 20;      // task and misordered videos keep at most this many frames, evenly spaced
  int validation_every = 10; // episode i of each group goes to validation when i % this == this - 1
  std::uint64_t seed = 0;
};

struct DatasetSummary {
  std::size_t episodes[2] = {0, 0};  // train, validation
  std::size_t frames[2] = {0, 0};
  std::uintmax_t bytes[2] = {0, 0};
};

// Writes DIR/train.bin, DIR/validation.bin and DIR/manifest.json; `progress(done, total)` is called
// after every episode. Deterministic given the config.
DatasetSummary make_dataset(const DatasetConfig& config, const std::filesystem::path& dir,
                            const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace victor::toyworld
