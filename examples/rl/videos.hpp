// Rendered training videos made in memory from the toy world's experts: motion-level videos and
// arbitrary movement (what VICtoR trains on, §4.3) and full-length task videos (what the baselines
// and `victor-task` train on, Appendix D "Training Data Details").
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "experts.hpp"
#include "observation.hpp"
#include "render.hpp"
#include "tasks.hpp"
#include "victor/knowledge/schema.hpp"
#include "victor/motion/training_video.hpp"

namespace victor::rl {

namespace tw = victor::toyworld;

// Videos whose frames live in `frames` (a deque, so views stay valid as it grows). `motion` of a
// task video is the task index; of a motion video, the schema's MotionId.
struct VideoSet {
  std::deque<Image> frames;
  std::vector<TrainingVideo> videos;
  std::vector<std::vector<float>> progress;  // per video and frame: the annotated fraction done

  VideoSet() = default;
  VideoSet(const VideoSet&) = delete;  // videos point into frames
  VideoSet& operator=(const VideoSet&) = delete;
  VideoSet(VideoSet&&) = default;
  VideoSet& operator=(VideoSet&&) = default;

  // Adds `r` from its frame `first` on.
  void add(const tw::Rollout& r, MotionId label, const tw::Renderer& renderer, const tw::SchemaMap& map,
           MotionId mimics = arbitrary_motion, std::size_t first = 0) {
    if (r.progress.size() != r.frames.size())
      throw error("VideoSet::add: the rollout has " + std::to_string(r.frames.size()) + " frames but " +
                  std::to_string(r.progress.size()) + " progress values, expected one per frame");
    if (first >= r.frames.size())
      throw error("VideoSet::add: cannot begin at frame " + std::to_string(first) + " of a " +
                  std::to_string(r.frames.size()) + "-frame rollout");
    TrainingVideo v;
    v.motion = label;
    v.mimics = mimics;
    for (std::size_t f = first; f < r.frames.size(); ++f) {
      frames.emplace_back();
      renderer.render(r.frames[f], frames.back());
      v.frames.push_back(frames.back().view());
      v.states.push_back(map.states(r.frames[f].states()));
    }
    videos.push_back(std::move(v));
    progress.emplace_back(r.progress.begin() + std::ptrdiff_t(first), r.progress.end());
  }
};

// Calls use(video, s) on up to `per_motion` successful expert videos of `motion` with 3 frames or more from frame
// `first` on, trying at most 4 * per_motion seeds s drawn from `seed`; each video runs from start(s).
template <class Start, class Use>
void expert_motion_videos(tw::Motion motion, int per_motion, std::uint64_t seed, Start start, Use use,
                          std::size_t first = 0) {
  int made = 0;
  for (std::uint64_t attempt = 0; made < per_motion && attempt < std::uint64_t(per_motion) * 4; ++attempt) {
    const std::uint64_t s = tw::Rng::derive(seed, std::uint64_t(motion) * 100000 + attempt);
    const tw::Rollout r = tw::run_motion(start(s), motion, s + 1);
    if (!r.success || r.frames.size() < first + 3) continue;
    use(r, s);
    ++made;
  }
}

// `per_motion` successful expert videos of every motion, each from a random valid start; a `handover` share of
// them (drawn per video) starts where another object's stage has just ended (toyworld::handover_start). With
// `skip_start` (ZooSettings::skip_start_frame) each video begins at its first command's frame, 3 frames or more.
inline VideoSet motion_videos(const Schema& schema, int per_motion, tw::FrameFormat frame, std::uint64_t seed,
                              double handover = 0, bool skip_start = false) {
  VideoSet set;
  const tw::Renderer renderer(frame);
  const tw::SchemaMap map(schema);
  for (int m = 0; m < tw::motion_count; ++m) {
    const auto motion = tw::Motion(m);
    auto start = [&](std::uint64_t s) {
      const bool after_other = handover > 0 && tw::Rng(tw::Rng::derive(s, 2)).uniform() < handover;
      return after_other ? tw::handover_start(motion, s) : tw::random_start(motion, s);
    };
    const std::size_t first = skip_start ? 1 : 0;
    expert_motion_videos(
        motion, per_motion, seed, start,
        [&](const tw::Rollout& r, std::uint64_t) {
          set.add(r, map.motion(motion), renderer, map, arbitrary_motion, first);
        },
        first);
  }
  return set;
}

inline VideoSet arbitrary_videos(const Schema& schema, int count, int length, tw::FrameFormat frame,
                                 std::uint64_t seed) {
  VideoSet set;
  const tw::Renderer renderer(frame);
  const tw::SchemaMap map(schema);
  for (int i = 0; i < count; ++i)
    set.add(tw::run_arbitrary(tw::Rng::derive(seed, std::uint64_t(i)), length), arbitrary_motion, renderer, map);
  return set;
}

// Beyond the paper (ZooSettings::decoys): appends to `set`, as arbitrary movement that mimics its motion
// (TrainingVideo::mimics), `per_motion` decoys (toyworld::run_decoy) of every motion that has them, each of a
// fresh expert video from a random start.
inline void add_decoy_videos(VideoSet& set, const Schema& schema, int per_motion, tw::FrameFormat frame,
                             std::uint64_t seed) {
  const tw::Renderer renderer(frame);
  const tw::SchemaMap map(schema);
  for (int m = 0; m < tw::motion_count; ++m) {
    const auto motion = tw::Motion(m);
    if (!tw::has_decoy(motion)) continue;
    expert_motion_videos(
        motion, per_motion, seed, [&](std::uint64_t s) { return tw::random_start(motion, s); },
        [&](const tw::Rollout& r, std::uint64_t s) {
          set.add(tw::run_decoy(r, motion, s + 2), arbitrary_motion, renderer, map, map.motion(motion));
        });
  }
}

// `per_task` successful expert demonstrations of every task, labelled with the task index.
inline VideoSet task_videos(const Schema& schema, int per_task, tw::FrameFormat frame, std::uint64_t seed) {
  VideoSet set;
  const tw::Renderer renderer(frame);
  const tw::SchemaMap map(schema);
  for (int t = 0; t < tw::task_count; ++t) {
    int made = 0;
    for (std::uint64_t attempt = 0; made < per_task && attempt < std::uint64_t(per_task) * 4; ++attempt) {
      const tw::Rollout r = tw::run_task(t, tw::Rng::derive(seed, std::uint64_t(t) * 100000 + attempt));
      if (!r.success || r.frames.size() < 3) continue;
      set.add(r, MotionId(t), renderer, map);
      ++made;
    }
  }
  return set;
}

}  // namespace victor::rl
