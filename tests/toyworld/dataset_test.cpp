// Datasets: generation round-trips through the reader, is deterministic, and bad files give
// clear victor::format_error messages.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "dataset.hpp"
#include "dataset_writer.hpp"
#include "experts.hpp"

using namespace victor::toyworld;
namespace fs = std::filesystem;

namespace {
// The scratch directory of this process, removed when the tests end.
struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("victor-toyworld-test-" + std::to_string(::getpid())), ec);
  }
} scratch_cleanup;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("victor-toyworld-test-" + std::to_string(::getpid())) / name;
  fs::create_directories(p.parent_path());
  return p;
}
DatasetConfig small() {
  DatasetConfig c;
  c.per_motion = 4, c.per_task = 2, c.arbitrary = 4, c.per_misordered = 2, c.size = 48, c.task_frames = 12;
  c.validation_every = 2, c.seed = 5;
  return c;
}
std::vector<char> bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void put(const fs::path& p, const std::vector<char>& b) {
  std::ofstream(p, std::ios::binary).write(b.data(), std::streamsize(b.size()));
}
// The dataset shared by the tests below, generated once.
const fs::path& dataset_dir() {
  static const fs::path dir = [] {
    const fs::path d = scratch("small");
    make_dataset(small(), d);
    return d;
  }();
  return dir;
}
}  // namespace

TEST_CASE("a generated dataset round-trips through the reader", "[toyworld][dataset]") {
  const DatasetConfig c = small();
  const fs::path dir = scratch("roundtrip");
  std::size_t ticks = 0;
  const DatasetSummary s = make_dataset(c, dir, [&](std::size_t, std::size_t) { ++ticks; });
  const auto cases = misordered_cases();
  const std::size_t total = std::size_t(c.per_motion) * motion_count + c.arbitrary + std::size_t(c.per_task) * task_count +
                            c.per_misordered * cases.size();
  CHECK(ticks == total);
  CHECK(s.episodes[0] + s.episodes[1] == total);

  std::ifstream mf(dir / "manifest.json");
  const auto manifest = nlohmann::json::parse(mf);
  CHECK(manifest["format_version"] == dataset_version);
  CHECK(manifest["image"]["width"] == c.size);
  CHECK(manifest["motions"].size() == std::size_t(motion_count));
  CHECK(manifest["tasks"].size() == std::size_t(task_count));

  std::array<int, motion_count> per_motion{};
  for (Split split : {Split::train, Split::validation}) {
    const DatasetReader r(dir, split);
    const int si = split == Split::validation;
    REQUIRE(r.episode_count() == s.episodes[si]);
    REQUIRE(r.frame_count() == s.frames[si]);
    CHECK(fs::file_size(split_path(dir, split)) == s.bytes[si]);
    CHECK(manifest["splits"][std::string(split_name(split))]["frames"] == s.frames[si]);
    CHECK((r.width() == c.size && r.height() == c.size));
    for (auto kind : {EpisodeKind::motion, EpisodeKind::arbitrary, EpisodeKind::task, EpisodeKind::misordered})
      CHECK_FALSE(r.episodes_of(kind).empty());
    for (std::size_t e = 0; e < r.episode_count(); ++e) {
      const EpisodeInfo& ep = r.episode(e);
      if (ep.kind == EpisodeKind::motion) {
        ++per_motion[ep.motion];
        CHECK(manifest["motions"][ep.motion]["episodes"][std::string(split_name(split))] >= 1);
      }
      if (ep.kind == EpisodeKind::task || ep.kind == EpisodeKind::misordered) CHECK(ep.frame_count <= std::uint32_t(c.task_frames));
      float last_progress = -1;
      for (std::size_t i = 0; i < ep.frame_count; ++i) {
        const FrameLabel l = r.label(e, i);
        const victor::ImageView f = r.frame(e, i);
        REQUIRE((f.width == c.size && f.channels == 3));
        CHECK(f.data == r.frame(ep.first_frame + i).data);
        // Labels agree with each other: states with the state vector, the episode's motion.
        CHECK((l.states[Object::drawer] == state::open) == (l.state_vector[sv::drawer] >= geom::open_threshold));
        CHECK((l.states[Object::box] == state::open) == (l.state_vector[sv::lid] >= geom::open_threshold));
        CHECK((l.states[Object::light] == state::open) == (l.state_vector[sv::light] == 1));
        CHECK(l.state_vector[sv::support + l.states[Object::blue_block]] == 1);
        if (ep.kind == EpisodeKind::motion) {
          CHECK(l.motion == ep.motion);
          CHECK(l.step == i);
          CHECK(l.progress >= last_progress);
          last_progress = l.progress;
        }
        if (ep.kind == EpisodeKind::arbitrary) CHECK(l.motion == -1);
        // A block labelled hidden is not drawn (the renderer test checks that visible ones are).
        const PixelBox& bb = l.boxes[int(Object::blue_block)];
        bool blue = false;
        for (int y = 0; y < f.height && !blue; ++y)
          for (int x = 0; x < f.width && !blue; ++x) {
            const auto* p = f.pixel(x, y);
            blue = p[2] > 150 && p[0] < 60 && p[1] < 100;
          }
        if (!bb.visible) CHECK_FALSE(blue);
      }
      if (ep.kind == EpisodeKind::motion) {
        CHECK(r.label(e, 0).progress == 0.0f);
        CHECK(r.label(e, ep.frame_count - 1).progress == 1.0f);
      }
    }
  }
  for (int m = 0; m < motion_count; ++m) CHECK(per_motion[m] == c.per_motion);
}

TEST_CASE("dataset generation is deterministic given the seed", "[toyworld][dataset]") {
  DatasetConfig c = small();
  c.per_task = 1, c.per_misordered = 1;
  make_dataset(c, scratch("det-a"));
  make_dataset(c, scratch("det-b"));
  c.seed = 6;
  make_dataset(c, scratch("det-c"));
  CHECK(bytes(scratch("det-a") / "train.bin") == bytes(scratch("det-b") / "train.bin"));
  CHECK(bytes(scratch("det-a") / "train.bin") != bytes(scratch("det-c") / "train.bin"));
}

// DatasetConfig::views (make-dataset --views 2): each frame stacks a steeper camera's view below the front
// camera's, so the frames are twice as high; the front view, the labels and the boxes are the one-view dataset's.
TEST_CASE("a dataset of two camera views stacks them in every frame", "[toyworld][dataset]") {
  DatasetConfig c = small();
  c.per_motion = 1, c.per_task = 1, c.arbitrary = 1, c.per_misordered = 1, c.size = 32;
  make_dataset(c, scratch("views-1"));
  c.views = 2;
  make_dataset(c, scratch("views-2"));
  std::ifstream mf(scratch("views-2") / "manifest.json");
  const auto manifest = nlohmann::json::parse(mf);
  CHECK(manifest["image"]["views"] == 2);
  CHECK(manifest["image"]["height"] == 64);
  const DatasetReader one(scratch("views-1"), Split::train), two(scratch("views-2"), Split::train);
  CHECK((two.width() == 32 && two.height() == 64));
  REQUIRE(two.frame_count() == one.frame_count());
  REQUIRE(two.frame_count() > 0);
  const std::size_t half = 32 * 32 * 3;
  bool steep_differs = false;
  for (std::size_t e = 0; e < two.episode_count(); ++e)
    for (std::size_t i = 0; i < two.episode(e).frame_count; ++i) {
      const std::uint8_t *a = one.frame(e, i).data, *b = two.frame(e, i).data;
      REQUIRE(std::memcmp(a, b, half) == 0);  // the front camera's view on top
      steep_differs = steep_differs || std::memcmp(a, b + half, half) != 0;
      const GroundTruthBoxes ba = one.label(e, i).boxes, bb = two.label(e, i).boxes;
      for (int o = 0; o < object_count; ++o)  // in the front view
        CHECK((ba[o].x0 == bb[o].x0 && ba[o].y0 == bb[o].y0 && ba[o].x1 == bb[o].x1 && ba[o].y1 == bb[o].y1));
    }
  CHECK(steep_differs);
  c.views = 3;
  CHECK_THROWS_WITH(make_dataset(c, scratch("views-3")), Catch::Contains("--views must be 1 or 2"));
}

TEST_CASE("bad dataset files give clear format errors", "[toyworld][dataset]") {
  const std::vector<char> good = bytes(split_path(dataset_dir(), Split::validation));
  REQUIRE(good.size() > 1000);
  const fs::path bad = scratch("bad.bin");
  auto expect = [&](const std::vector<char>& b, const std::string& phrase) {
    put(bad, b);
    INFO(phrase);
    CHECK_THROWS_AS(DatasetReader(bad), victor::format_error);
    CHECK_THROWS_WITH(DatasetReader(bad), Catch::Contains(phrase) && Catch::Contains(bad.string()));
  };
  auto with = [&](std::size_t at, const void* v, std::size_t n) {
    std::vector<char> b = good;
    std::memcpy(b.data() + at, v, n);
    return b;
  };
  expect({}, "shorter than the 64-byte header");
  expect(std::vector<char>(good.begin(), good.begin() + 40), "shorter than the 64-byte header");
  expect(std::vector<char>(good.begin(), good.end() - 1), "truncated");
  expect(std::vector<char>(good.begin(), good.begin() + std::ptrdiff_t(good.size() / 2)), "truncated");
  std::vector<char> longer = good;
  longer.push_back(0);
  expect(longer, "trailing bytes");
  expect(with(0, "NOTTOYWD", 8), "wrong magic");
  const std::uint32_t v2 = 2, w0 = 3, motions = 14;
  expect(with(8, &v2, 4), "format version 2");
  expect(with(12, &w0, 4), "image size");
  expect(with(28, &motions, 4), "vocabulary");
  const std::uint64_t huge = std::uint64_t(1) << 60, one_more_frame = DatasetReader(dataset_dir(), Split::validation).frame_count() + 1;
  expect(with(56, &huge, 8), "more than the file");
  expect(with(56, &one_more_frame, 8), "truncated");
  expect(with(48, &huge, 8), "more than the file");
  // Garbage of the right size after a valid header.
  std::vector<char> garbage = good;
  for (std::size_t i = 64; i < garbage.size(); ++i) garbage[i] = char((i * 2654435761u) >> 13);
  put(bad, garbage);
  CHECK_THROWS_AS(DatasetReader(bad), victor::format_error);
  // Episode table and label fields.
  const DatasetReader ok(dataset_dir(), Split::validation);
  const std::size_t table = 64 + ok.frame_count() * std::size_t(ok.width()) * ok.height() * 3;
  const std::uint8_t kind9 = 9;
  const std::int32_t motion99 = 99;
  const std::uint32_t zero = 0;
  expect(with(table, &kind9, 1), "episode 0: kind 9");
  expect(with(table + 4, &motion99, 4), "motion 99");
  expect(with(table + 24, &zero, 4), "do not continue");
  const std::size_t labels = table + ok.episode_count() * episode_record_bytes;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expect(with(labels + 4, &nan, 4), "frame 0: progress");
  const std::uint8_t state7 = 7;
  expect(with(labels + 12, &state7, 1), "state 7 of drawer");
}

TEST_CASE("missing dataset files are io errors", "[toyworld][dataset]") {
  CHECK_THROWS_AS(DatasetReader(scratch("nothing-here.bin")), victor::io_error);
  CHECK_THROWS_AS(DatasetReader(fs::temp_directory_path()), victor::io_error);
  const DatasetReader r(dataset_dir(), Split::train);
  CHECK_THROWS_AS(r.frame(r.frame_count()), victor::shape_error);
  CHECK_THROWS_AS(r.episode(r.episode_count()), victor::shape_error);
  CHECK_THROWS_AS(r.frame(0, r.episode(0).frame_count), victor::shape_error);
}
