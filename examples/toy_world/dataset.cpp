// The dataset reader (see dataset.hpp and DATASET.md).
#include "dataset.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "dataset_records.hpp"
#include "victor/error.hpp"

namespace victor::toyworld {

namespace {
bool finite_in(float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; }
}  // namespace

DatasetReader::DatasetReader(const std::filesystem::path& file) : name_(file.string()) {
  const int fd = ::open(name_.c_str(), O_RDONLY);
  if (fd < 0) throw io_error("dataset \"" + name_ + "\": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw io_error("dataset \"" + name_ + "\": not a regular file");
  }
  size_ = std::size_t(st.st_size);
  if (size_ > 0) {
    void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      ::close(fd);
      throw io_error("dataset \"" + name_ + "\": cannot map: " + std::strerror(errno));
    }
    data_ = static_cast<const std::uint8_t*>(m);
  }
  ::close(fd);
  try {
    auto fail = [&](const std::string& what) { throw format_error("dataset \"" + name_ + "\": " + what); };
    if (size_ < dataset_header_bytes) fail("file of " + std::to_string(size_) + " bytes is shorter than the 64-byte header");
    if (std::memcmp(data_, dataset_magic, 8) != 0) fail("wrong magic, expected \"VTOYWRLD\" (not a toy-world dataset)");
    const records::Header h = records::read_header(data_);
    if (h.version != dataset_version)
      fail("format version " + std::to_string(h.version) + ", expected " + std::to_string(dataset_version));
    if (h.width < 8 || h.width > 8192 || h.height < 8 || h.height > 8192 || h.channels != 3)
      fail("image size " + std::to_string(h.width) + "x" + std::to_string(h.height) + "x" + std::to_string(h.channels) +
           ", expected 8..8192 pixels per side and 3 channels");
    if (h.objects != object_count || h.motions != motion_count || h.tasks != task_count || h.state_size != sv::size ||
        h.vocabulary != vocabulary_hash())
      fail("vocabulary (objects " + std::to_string(h.objects) + ", motions " + std::to_string(h.motions) + ", tasks " +
           std::to_string(h.tasks) + ", state size " + std::to_string(h.state_size) +
           ") differs from this toy world's (4, 15, 11, 26 and its strings)");
    width_ = int(h.width), height_ = int(h.height);
    frame_bytes_ = std::size_t(h.width) * h.height * 3;
    // Sizes from the header are checked against the file size before anything is read, without overflow.
    const std::size_t room = size_ - dataset_header_bytes;
    const std::size_t per_frame = frame_bytes_ + label_record_bytes;
    if (h.frames > room / per_frame || h.episodes > room / episode_record_bytes)
      fail("header counts " + std::to_string(h.episodes) + " episodes and " + std::to_string(h.frames) +
           " frames, more than the file's " + std::to_string(size_) + " bytes can hold (truncated?)");
    const std::size_t expected = dataset_header_bytes + std::size_t(h.frames) * per_frame +
                                 std::size_t(h.episodes) * episode_record_bytes;
    if (expected != size_)
      fail("file has " + std::to_string(size_) + " bytes, the header's counts (" + std::to_string(h.episodes) +
           " episodes, " + std::to_string(h.frames) + " frames) need " + std::to_string(expected) +
           (size_ < expected ? " (truncated)" : " (trailing bytes)"));
    frame_count_ = std::size_t(h.frames);
    const std::uint8_t* table = data_ + dataset_header_bytes + frame_count_ * frame_bytes_;
    labels_ = table + std::size_t(h.episodes) * episode_record_bytes;

    episodes_.reserve(std::size_t(h.episodes));
    std::uint64_t next = 0;
    for (std::size_t e = 0; e < h.episodes; ++e) {
      std::uint8_t kind = 0;
      const EpisodeInfo ep = records::read_episode(table + e * episode_record_bytes, kind);
      const std::string where = "episode " + std::to_string(e) + ": ";
      if (kind > std::uint8_t(EpisodeKind::misordered)) fail(where + "kind " + std::to_string(kind) + ", expected 0..3");
      if (ep.first_frame != next || ep.frame_count == 0 || ep.frame_count > frame_count_ - next)
        fail(where + "frames [" + std::to_string(ep.first_frame) + ", +" + std::to_string(ep.frame_count) +
             ") do not continue the previous episode at frame " + std::to_string(next) + " within " +
             std::to_string(frame_count_) + " frames");
      const bool motion_kind = ep.kind == EpisodeKind::motion, task_kind = ep.kind == EpisodeKind::task ||
                                                                             ep.kind == EpisodeKind::misordered;
      if (motion_kind ? (ep.motion < 0 || ep.motion >= motion_count) : ep.motion != -1)
        fail(where + "motion " + std::to_string(ep.motion) + " does not fit its kind");
      if (task_kind ? (ep.task < 0 || ep.task >= task_count) : ep.task != -1)
        fail(where + "task " + std::to_string(ep.task) + " does not fit its kind");
      if (ep.kind == EpisodeKind::misordered ? ep.stage < 1 : ep.stage != -1)
        fail(where + "stage " + std::to_string(ep.stage) + " does not fit its kind");
      next += ep.frame_count;
      episodes_.push_back(ep);
    }
    if (next != frame_count_)
      fail("episodes cover " + std::to_string(next) + " frames, the header says " + std::to_string(frame_count_));
    for (std::size_t f = 0; f < frame_count_; ++f) {
      const FrameLabel l = label(f);
      const std::string where = "frame " + std::to_string(f) + ": ";
      if (l.motion < -1 || l.motion >= motion_count) fail(where + "motion " + std::to_string(l.motion) + ", expected -1..14");
      if (!finite_in(l.progress, 0.f, 1.f)) fail(where + "progress " + std::to_string(l.progress) + ", expected [0, 1]");
      for (int o = 0; o < object_count; ++o)
        if (l.states.s[o] >= state_counts[o])
          fail(where + "state " + std::to_string(l.states.s[o]) + " of " + std::string(object_names[o]) + " out of range");
      for (const auto& b : l.boxes)
        for (float v : {b.x0, b.y0, b.x1, b.y1})
          if (!finite_in(v, -1.f, float(std::max(width_, height_)) + 1.f)) fail(where + "box coordinate out of the image");
      for (float v : l.state_vector)
        if (!std::isfinite(v)) fail(where + "state vector not finite");
    }
  } catch (...) {
    unmap();
    throw;
  }
}

DatasetReader::~DatasetReader() { unmap(); }

void DatasetReader::unmap() {
  if (data_) ::munmap(const_cast<std::uint8_t*>(data_), size_);
  data_ = nullptr;
}

DatasetReader::DatasetReader(DatasetReader&& o) noexcept
    : name_(std::move(o.name_)), data_(std::exchange(o.data_, nullptr)), size_(o.size_), width_(o.width_),
      height_(o.height_), frame_bytes_(o.frame_bytes_), frame_count_(o.frame_count_), labels_(o.labels_),
      episodes_(std::move(o.episodes_)) {}

DatasetReader& DatasetReader::operator=(DatasetReader&& o) noexcept {
  if (this != &o) {
    unmap();
    name_ = std::move(o.name_);
    data_ = std::exchange(o.data_, nullptr);
    size_ = o.size_, width_ = o.width_, height_ = o.height_, frame_bytes_ = o.frame_bytes_;
    frame_count_ = o.frame_count_, labels_ = o.labels_, episodes_ = std::move(o.episodes_);
  }
  return *this;
}

const EpisodeInfo& DatasetReader::episode(std::size_t e) const {
  if (e >= episodes_.size())
    throw shape_error("dataset \"" + name_ + "\": episode " + std::to_string(e) + " of " + std::to_string(episodes_.size()));
  return episodes_[e];
}

std::vector<std::size_t> DatasetReader::episodes_of(EpisodeKind kind) const {
  std::vector<std::size_t> out;
  for (std::size_t e = 0; e < episodes_.size(); ++e)
    if (episodes_[e].kind == kind) out.push_back(e);
  return out;
}

std::vector<std::size_t> DatasetReader::motion_episodes(Motion m) const {
  std::vector<std::size_t> out;
  for (std::size_t e = 0; e < episodes_.size(); ++e)
    if (episodes_[e].kind == EpisodeKind::motion && episodes_[e].motion == int(m)) out.push_back(e);
  return out;
}

std::size_t DatasetReader::global_index(std::size_t e, std::size_t i) const {
  const EpisodeInfo& ep = episode(e);
  if (i >= ep.frame_count)
    throw shape_error("dataset \"" + name_ + "\": frame " + std::to_string(i) + " of episode " + std::to_string(e) +
                      " which has " + std::to_string(ep.frame_count));
  return std::size_t(ep.first_frame) + i;
}

ImageView DatasetReader::frame(std::size_t f) const {
  if (f >= frame_count_)
    throw shape_error("dataset \"" + name_ + "\": frame " + std::to_string(f) + " of " + std::to_string(frame_count_));
  return {data_ + dataset_header_bytes + f * frame_bytes_, width_, height_, 3, 0};
}

FrameLabel DatasetReader::label(std::size_t f) const {
  if (f >= frame_count_)
    throw shape_error("dataset \"" + name_ + "\": label " + std::to_string(f) + " of " + std::to_string(frame_count_));
  return records::read_label(labels_ + f * label_record_bytes);
}

}  // namespace victor::toyworld
