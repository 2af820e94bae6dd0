// Byte layout of the dataset's header, episode records and frame labels (DATASET.md), shared by the
// writer and the reader so that the two cannot drift apart.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>

#include "dataset.hpp"

namespace victor::toyworld::records {

static_assert(std::endian::native == std::endian::little, "the dataset format is little-endian");

template <class T>
void put(std::uint8_t*& p, T v) {
  std::memcpy(p, &v, sizeof(T));
  p += sizeof(T);
}
template <class T>
T get(const std::uint8_t*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

struct Header {
  std::uint32_t version = dataset_version, width = 0, height = 0, channels = 3;
  std::uint32_t objects = object_count, motions = motion_count, tasks = task_count, state_size = sv::size;
  std::uint64_t vocabulary = 0, episodes = 0, frames = 0;
};

inline void write_header(const Header& h, std::uint8_t* p) {
  std::memcpy(p, dataset_magic, 8);
  p += 8;
  for (std::uint32_t v : {h.version, h.width, h.height, h.channels, h.objects, h.motions, h.tasks, h.state_size}) put(p, v);
  for (std::uint64_t v : {h.vocabulary, h.episodes, h.frames}) put(p, v);
}
inline Header read_header(const std::uint8_t* p) {  // after the magic was checked
  p += 8;
  Header h;
  for (std::uint32_t* v : {&h.version, &h.width, &h.height, &h.channels, &h.objects, &h.motions, &h.tasks, &h.state_size})
    *v = get<std::uint32_t>(p);
  for (std::uint64_t* v : {&h.vocabulary, &h.episodes, &h.frames}) *v = get<std::uint64_t>(p);
  return h;
}

inline void write_episode(const EpisodeInfo& e, std::uint8_t* p) {
  put(p, std::uint8_t(e.kind));
  for (int i = 0; i < 3; ++i) put(p, std::uint8_t(0));
  put(p, std::int32_t(e.motion));
  put(p, std::int32_t(e.task));
  put(p, std::int32_t(e.stage));
  put(p, e.first_frame);
  put(p, e.frame_count);
  put(p, e.source_steps);
}
inline EpisodeInfo read_episode(const std::uint8_t* p, std::uint8_t& kind) {
  EpisodeInfo e;
  kind = get<std::uint8_t>(p);
  p += 3;
  e.kind = EpisodeKind(kind);
  e.motion = get<std::int32_t>(p);
  e.task = get<std::int32_t>(p);
  e.stage = get<std::int32_t>(p);
  e.first_frame = get<std::uint64_t>(p);
  e.frame_count = get<std::uint32_t>(p);
  e.source_steps = get<std::uint32_t>(p);
  return e;
}

inline void write_label(const FrameLabel& l, std::uint8_t* p) {
  put(p, std::int32_t(l.motion));
  put(p, l.progress);
  put(p, l.step);
  for (int s : l.states.s) put(p, std::uint8_t(s));
  for (const auto& b : l.boxes)
    for (float v : {b.x0, b.y0, b.x1, b.y1}) put(p, v);
  for (const auto& b : l.boxes) put(p, std::uint8_t(b.visible));
  for (float v : l.state_vector) put(p, v);
}
inline FrameLabel read_label(const std::uint8_t* p) {
  FrameLabel l;
  l.motion = get<std::int32_t>(p);
  l.progress = get<float>(p);
  l.step = get<std::uint32_t>(p);
  for (int& s : l.states.s) s = get<std::uint8_t>(p);
  for (auto& b : l.boxes)
    for (float* v : {&b.x0, &b.y0, &b.x1, &b.y1}) *v = get<float>(p);
  for (auto& b : l.boxes) b.visible = get<std::uint8_t>(p) != 0;
  for (float& v : l.state_vector) v = get<float>(p);
  return l;
}

}  // namespace victor::toyworld::records
