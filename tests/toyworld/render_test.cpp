// The renderer: deterministic, any size, the light, drawer and lid visible, and ground-truth boxes
// that contain their objects.
#include <catch2/catch.hpp>

#include <algorithm>

#include "experts.hpp"
#include "render.hpp"

using namespace victor::toyworld;

namespace {
World world(WorldStates s, std::uint64_t seed = 1) {
  World w;
  w.reset(s, seed);
  return w;
}
// Pixels that are the block's blue (its top or its darker front face).
std::size_t blue_pixels(const victor::Image& img, const PixelBox* inside = nullptr) {
  std::size_t n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto* p = img.pixels.data() + (std::size_t(y) * img.width + x) * 3;
      if (!(p[2] > 150 && p[0] < 60 && p[1] < 100)) continue;
      if (inside && (x + 0.5f < inside->x0 || x + 0.5f > inside->x1 || y + 0.5f < inside->y0 || y + 0.5f > inside->y1)) continue;
      ++n;
    }
  return n;
}
std::size_t differing_pixels(const victor::Image& a, const victor::Image& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); i += 3) n += !std::equal(&a.pixels[i], &a.pixels[i] + 3, &b.pixels[i]);
  return n;
}
}  // namespace

TEST_CASE("rendering is deterministic and sized as asked", "[toyworld][render]") {
  const Rollout r = run_task(task_index("open the drawer then move the blue block to the drawer"), 4);
  for (int size : {64, 224}) {
    const Renderer a(size, size), b(size, size);
    victor::Image x, y;
    for (const World& w : r.frames) {
      a.render(w, x);
      b.render(w, y);
      REQUIRE(x.width == size);
      REQUIRE(x.pixels == y.pixels);
    }
    a.render(r.frames.front(), y);  // re-rendering an earlier world gives the earlier image again
    victor::Image z;
    a.render(r.frames.front(), z);
    CHECK(y.pixels == z.pixels);
  }
  const Renderer wide(96, 48);
  victor::Image img;
  wide.render(r.frames.front(), img);
  CHECK((img.width == 96 && img.height == 48));
  CHECK_THROWS_AS(Renderer(4, 64), victor::shape_error);
}

// Beyond the paper, two views: the front camera's on top, exactly as alone, and a steeper camera's below it, which
// shows a move along the front camera's line of sight, (0, 0.55, 0.68), that the front camera sees only as a
// shadow's move.
TEST_CASE("a frame of two views stacks the front camera above a steeper one", "[toyworld][render]") {
  const Renderer one(64, 64), two(64, 64, 2), also(FrameFormat{.size = 64, .views = 2});
  CHECK((two.width() == 64 && two.height() == 128 && two.views() == 2 && one.views() == 1));
  World near = world({{state::closed, state::closed, state::closed, state::on_table}});
  near.teleport_gripper({0.5, 0.45, 0.15});
  World far = near;
  far.teleport_gripper({0.5, 0.45 + 0.55 * 0.3, 0.15 + 0.68 * 0.3});
  victor::Image front, stacked, again, front_far, stacked_far;
  one.render(near, front);
  two.render(near, stacked);
  also.render(near, again);
  one.render(far, front_far);
  two.render(far, stacked_far);
  REQUIRE((stacked.width == 64 && stacked.height == 128));
  CHECK(stacked.pixels == again.pixels);
  const auto top = [](const victor::Image& img) {
    victor::Image t(img.width, img.width);
    std::copy_n(img.pixels.begin(), t.pixels.size(), t.pixels.begin());
    return t;
  };
  const auto bottom = [](const victor::Image& img) {
    victor::Image b(img.width, img.height - img.width);
    std::copy(img.pixels.begin() + std::ptrdiff_t(img.width) * img.width * 3, img.pixels.end(), b.pixels.begin());
    return b;
  };
  CHECK(top(stacked).pixels == front.pixels);
  CHECK(top(stacked_far).pixels == front_far.pixels);
  CHECK(differing_pixels(top(stacked), bottom(stacked)) >= 500);  // another camera, not a copy
  const std::size_t seen_front = differing_pixels(front, front_far), seen_high = differing_pixels(bottom(stacked),
                                                                                                   bottom(stacked_far));
  INFO("front " << seen_front << ", high " << seen_high);
  CHECK(seen_high >= 3 * seen_front);
  CHECK(seen_high >= 60);
  CHECK_THROWS_WITH(Renderer(64, 64, 3), Catch::Contains("3 views, expected 1"));
  CHECK_THROWS_WITH(Renderer(64, 64, 0), Catch::Contains("0 views"));
  CHECK_THROWS_WITH(Renderer(64, 64, 1 << 30), Catch::Contains("1073741824 views"));  // refused before any product
}

TEST_CASE("the light, drawer and lid openings are visible", "[toyworld][render]") {
  const Renderer r(64, 64);
  const int c = state::closed, o = state::open, t = state::on_table;
  victor::Image base, light, drawer, lid;
  r.render(world({{c, c, c, t}}), base);
  r.render(world({{c, c, o, t}}), light);
  r.render(world({{o, c, c, t}}), drawer);
  r.render(world({{c, o, c, t}}), lid);
  CHECK(differing_pixels(base, light) >= 10);
  CHECK(differing_pixels(base, drawer) >= 30);
  CHECK(differing_pixels(base, lid) >= 30);
}

TEST_CASE("ground-truth boxes contain their objects and hidden blocks are not drawn", "[toyworld][render]") {
  const Renderer r(224, 224);
  victor::Image img;
  for (int k = 0; k < 3; ++k)
    for (int d = 0; d < 2; ++d)
      for (int b = 0; b < 2; ++b) {
        const World w = world({{d, b, state::closed, k}}, std::uint64_t(k * 4 + d * 2 + b));
        r.render(w, img);
        const GroundTruthBoxes boxes = r.boxes(w);
        for (const auto& box : boxes) {
          CHECK(box.x0 < box.x1);
          CHECK(box.y0 < box.y1);
          CHECK((box.x0 >= 0 && box.x1 <= 224 && box.y0 >= 0 && box.y1 <= 224));
        }
        const PixelBox& bb = boxes[int(Object::blue_block)];
        INFO("block state " << k << " drawer " << d << " box " << b);
        CHECK(bb.visible == w.block_accessible());
        if (bb.visible) {
          CHECK(blue_pixels(img, &bb) >= 50);
          CHECK(blue_pixels(img) == blue_pixels(img, &bb));
        } else {
          CHECK(blue_pixels(img) == 0);
        }
      }
}
