// Rasteriser of the toy world (see render.hpp). Each camera is a cabinet projection looking at the
// table from the front: u = x, v = y0 + y*sy - z*sz, so every axis-aligned cuboid is two rectangles
// (top face and front face), drawn back to front.
#include "render.hpp"

#include <algorithm>
#include <cstring>

#include "victor/error.hpp"

namespace victor::toyworld {

namespace {
// The front camera's v = v_origin + y*v_per_y - z*v_per_z, in image heights.
constexpr double v_origin = 0.28, v_per_y = 0.68, v_per_z = 0.55;
// The second view's steeper camera: a move along the front camera's line of sight, (0, 0.55, 0.68), shifts
// it by 0.37 image heights per unit, where the front camera sees only the gripper's shadow move.
constexpr double high_v_origin = 0.03, high_v_per_y = 0.92, high_v_per_z = 0.2;

constexpr Rgb wall{64, 70, 86}, table{206, 184, 146}, shadow{150, 132, 104};
constexpr Rgb cabinet{150, 96, 52}, tray_rim{178, 118, 66}, tray_inside{88, 54, 28}, drawer_panel{170, 110, 60},
    handle_c{235, 235, 240};
constexpr Rgb box_body{46, 128, 70}, box_inside{22, 54, 30}, lid_c{112, 196, 126}, holder_c{250, 250, 250};
constexpr Rgb lamp_post{120, 120, 130}, light_on{255, 232, 60}, light_halo{255, 246, 170}, light_off{58, 58, 62},
    button_base{90, 90, 96}, button_cap{220, 36, 36};
constexpr Rgb block_c{36, 76, 232}, arm{140, 142, 156}, palm{236, 122, 28}, finger{196, 88, 18};

Rgb shade(Rgb c, double f) { return {std::uint8_t(c.r * f), std::uint8_t(c.g * f), std::uint8_t(c.b * f)}; }
double v_of(double y, double z) { return v_origin + y * v_per_y - z * v_per_z; }  // in image heights

// Whether any of the block's top face is seen past what covers it when it rests in the drawer (the
// cabinet and the tray's front wall) or in the box (the lid), as draw_scene paints them.
bool block_seen(const World& w) {
  const double h = geom::block_half;
  const Vec3 b = w.block();
  if (w.holding() || w.block_support() == state::on_table) return true;
  const double top = b.z + h;
  if (w.block_support() == state::in_drawer)
    return b.y + h > geom::cabinet.hi.y &&
           v_of(std::max(geom::cabinet.hi.y, b.y - h), top) < v_of(w.drawer_front(), geom::tray_wall);
  return v_of(b.y - h, top) < v_of(w.lid_back(), w.lid().hi.z);
}
}  // namespace

struct Renderer::Canvas {
  std::uint8_t* px;  // the view's first row
  int w, h;          // the view's size
  double o = v_origin, vy = v_per_y, vz = v_per_z;

  double u(double x) const { return x * w; }
  double v(double y, double z) const { return (o + y * vy - z * vz) * h; }

  void rect(double u0, double v0, double u1, double v1, Rgb c) const {
    const int x0 = std::clamp(int(u0 + 0.5), 0, w), x1 = std::clamp(int(u1 + 0.5), 0, w);
    const int y0 = std::clamp(int(v0 + 0.5), 0, h), y1 = std::clamp(int(v1 + 0.5), 0, h);
    for (int y = y0; y < y1; ++y) {
      std::uint8_t* p = px + (std::ptrdiff_t(y) * w + x0) * 3;
      for (int x = x0; x < x1; ++x, p += 3) {
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
      }
    }
  }
  // Top face in colour c, front face darker.
  void cuboid(const Cuboid& b, Rgb c) const {
    if (b.hi.y <= b.lo.y || b.hi.x <= b.lo.x) return;
    rect(u(b.lo.x), v(b.lo.y, b.hi.z), u(b.hi.x), v(b.hi.y, b.hi.z), c);
    rect(u(b.lo.x), v(b.hi.y, b.hi.z), u(b.hi.x), v(b.hi.y, b.lo.z), shade(c, 0.72));
  }
  // A horizontal disc of radius r at height z, seen as an ellipse.
  void disc(double x, double y, double z, double r, Rgb c) const {
    const double cu = u(x), cv = v(y, z), ru = r * w, rv = r * vy * h;
    const int x0 = std::clamp(int(cu - ru), 0, w), x1 = std::clamp(int(cu + ru) + 1, 0, w);
    const int y0 = std::clamp(int(cv - rv), 0, h), y1 = std::clamp(int(cv + rv) + 1, 0, h);
    const double iu = 1.0 / (ru * ru), iv = 1.0 / (rv * rv);
    for (int yy = y0; yy < y1; ++yy) {
      const double dv = yy + 0.5 - cv;
      std::uint8_t* p = px + (std::ptrdiff_t(yy) * w + x0) * 3;
      for (int xx = x0; xx < x1; ++xx, p += 3) {
        const double du = xx + 0.5 - cu;
        if (du * du * iu + dv * dv * iv <= 1.0) {
          p[0] = c.r;
          p[1] = c.g;
          p[2] = c.b;
        }
      }
    }
  }
};

namespace {
// The whole image's height, once the view's size and the number of views are known to be valid.
int stacked_height(int width, int height, int views) {
  if (width < 8 || height < 8 || width > 8192 || height > 8192)
    throw shape_error("Renderer: image size " + std::to_string(width) + "x" + std::to_string(height) +
                      ", expected 8..8192 pixels per side");
  if (views < 1 || views > Renderer::max_views)
    throw shape_error("Renderer: " + std::to_string(views) + " views, expected 1 (the front camera) or " +
                      std::to_string(Renderer::max_views) + " (and a steeper one below it)");
  return height * views;
}
}  // namespace

Renderer::Renderer(int width, int height, int views)
    : width_(width), height_(stacked_height(width, height, views)), view_height_(height) {
  background_ = Image(width, height_, 3);
  for (int view = 0; view < views; ++view) {
    const Canvas c = canvas(background_.pixels.data(), view);
    c.rect(0, 0, width, c.v(0, 0), wall);
    c.rect(0, c.v(0, 0), width, height, table);
    c.cuboid(geom::lamp, lamp_post);
    c.cuboid(geom::button_base, button_base);
    c.cuboid(geom::cabinet, cabinet);
    c.cuboid(geom::box_body, box_body);
    const auto& b = geom::box_body;
    c.rect(c.u(b.lo.x + 0.02), c.v(b.lo.y + 0.02, b.hi.z), c.u(b.hi.x - 0.02), c.v(b.hi.y - 0.02, b.hi.z), box_inside);
  }
}

Renderer::Canvas Renderer::canvas(std::uint8_t* px, int view) const {
  Canvas c{px ? px + std::ptrdiff_t(view) * view_height_ * width_ * 3 : nullptr, width_, view_height_};
  if (view == 1) c.o = high_v_origin, c.vy = high_v_per_y, c.vz = high_v_per_z;
  return c;
}

void Renderer::render(const World& world, Image& out) const {
  if (out.width != width_ || out.height != height_ || out.channels != 3) out = Image(width_, height_, 3);
  render(world, out.pixels);
}

void Renderer::render(const World& world, std::span<std::uint8_t> out) const {
  if (out.size() < frame_bytes())
    throw shape_error("Renderer::render: buffer of " + std::to_string(out.size()) + " bytes, expected " +
                      std::to_string(frame_bytes()));
  std::memcpy(out.data(), background_.pixels.data(), frame_bytes());
  for (int view = 0; view < views(); ++view) draw_scene(world, canvas(out.data(), view));
}

void Renderer::draw_scene(const World& w, const Canvas& c) const {
  const double h = geom::block_half;
  const Vec3 g = w.gripper(), blk = w.block();

  // The gripper's shadow on whatever is below it tells its height.
  double ground = 0;
  for (const Cuboid* f : {&geom::cabinet, &geom::box_body, &geom::lamp})
    if (g.x >= f->lo.x && g.x <= f->hi.x && g.y >= f->lo.y && g.y <= f->hi.y) ground = f->hi.z + 0.02;
  if (g.z > ground) c.disc(g.x, g.y, ground, 0.035, shadow);

  // Drawer: the part of the tray pulled out of the cabinet, its contents, its front panel and handle.
  const double front = w.drawer_front(), cab = geom::cabinet.hi.y;
  const Cuboid tray = w.tray();
  c.cuboid({{tray.lo.x, cab, tray.lo.z}, {tray.hi.x, front, tray.hi.z}}, tray_rim);
  c.rect(c.u(tray.lo.x + 0.015), c.v(std::max(cab, tray.lo.y + 0.015), tray.hi.z), c.u(tray.hi.x - 0.015),
         c.v(front - 0.015, tray.hi.z), tray_inside);
  if (w.block_support() == state::in_drawer && !w.holding() && blk.y + h > cab)
    c.cuboid({{blk.x - h, std::max(cab, blk.y - h), blk.z - h}, {blk.x + h, blk.y + h, blk.z + h}}, block_c);
  c.rect(c.u(tray.lo.x), c.v(front, tray.hi.z), c.u(tray.hi.x), c.v(front, tray.lo.z), drawer_panel);
  const Vec3 hd = w.handle();
  c.cuboid({{hd.x - 0.05, front, hd.z - 0.02}, {hd.x + 0.05, front + 0.03, hd.z + 0.02}}, handle_c);

  // Light: the bulb on the lamp post, bright with a halo when on; the button cap sinks when pressed.
  const Vec3 bulb{0.49, 0.14, geom::lamp.hi.z};
  if (w.light_on()) {
    c.disc(bulb.x, bulb.y, bulb.z, 0.085, light_halo);
    c.disc(bulb.x, bulb.y, bulb.z, 0.055, light_on);
  } else {
    c.disc(bulb.x, bulb.y, bulb.z, 0.055, light_off);
  }
  const double cap = w.button_down() ? 0.045 : geom::button_top;
  c.cuboid({{geom::button_x - 0.025, geom::button_y - 0.025, 0.03}, {geom::button_x + 0.025, geom::button_y + 0.025, cap}},
           button_cap);

  // Box: a block at its back, then the sliding lid with its holder knob.
  if (w.block_support() == state::in_box && !w.holding())
    c.cuboid({{blk.x - h, blk.y - h, blk.z - h}, {blk.x + h, blk.y + h, blk.z + h}}, block_c);
  const Cuboid lid = w.lid();
  c.cuboid(lid, lid_c);
  const Vec3 hl = w.holder();
  c.cuboid({{hl.x - 0.03, hl.y - 0.03, lid.hi.z}, {hl.x + 0.03, hl.y + 0.03, lid.hi.z + 0.04}}, holder_c);

  if (w.block_support() == state::on_table || w.holding())
    c.cuboid({{blk.x - h, blk.y - h, blk.z - h}, {blk.x + h, blk.y + h, blk.z + h}}, block_c);

  // Gripper: arm from above, palm, and two fingers whose gap shows open, closed or holding. The open gap is
  // wide enough that at 64x64 open fingers stand a pixel or more clear of a held block's, as a camera shows them.
  c.rect(c.u(g.x - 0.012), 0, c.u(g.x + 0.012), c.v(g.y, g.z + 0.07), arm);
  c.cuboid({{g.x - 0.096, g.y - 0.02, g.z + 0.04}, {g.x + 0.096, g.y + 0.02, g.z + 0.07}}, palm);
  const double gap = w.holding() ? h + 0.008 : w.gripper_closed() ? 0.012 : 0.08;
  c.cuboid({{g.x - gap - 0.016, g.y - 0.015, g.z - 0.02}, {g.x - gap, g.y + 0.015, g.z + 0.04}}, finger);
  c.cuboid({{g.x + gap, g.y - 0.015, g.z - 0.02}, {g.x + gap + 0.016, g.y + 0.015, g.z + 0.04}}, finger);
}

GroundTruthBoxes Renderer::boxes(const World& w) const {
  const Canvas c = canvas(nullptr, 0);
  auto project = [&](const Cuboid& b) {
    return PixelBox{float(c.u(b.lo.x)), float(c.v(b.lo.y, b.hi.z)), float(c.u(b.hi.x)), float(c.v(b.hi.y, b.lo.z))};
  };
  auto unite = [](PixelBox a, const PixelBox& b) {
    a.x0 = std::min(a.x0, b.x0), a.y0 = std::min(a.y0, b.y0), a.x1 = std::max(a.x1, b.x1), a.y1 = std::max(a.y1, b.y1);
    return a;
  };
  auto clip = [&](PixelBox b) {
    b.x0 = std::clamp(b.x0, 0.f, float(width_)), b.x1 = std::clamp(b.x1, 0.f, float(width_));
    b.y0 = std::clamp(b.y0, 0.f, float(view_height_)), b.y1 = std::clamp(b.y1, 0.f, float(view_height_));
    return b;
  };
  const double h = geom::block_half;
  const Vec3 hd = w.handle(), blk = w.block();
  GroundTruthBoxes out;
  PixelBox drawer = unite(project(geom::cabinet), project({{hd.x - 0.05, hd.y - 0.015, hd.z - 0.02}, {hd.x + 0.05, hd.y + 0.015, hd.z + 0.02}}));
  drawer = unite(drawer, project({{geom::tray_x0, geom::cabinet.hi.y, 0.02}, {geom::tray_x1, w.drawer_front(), geom::tray_wall}}));
  out[int(Object::drawer)] = clip(drawer);
  out[int(Object::box)] = clip(unite(project(geom::box_body), project(w.lid())));
  PixelBox light = unite(project(geom::lamp), project(geom::button_base));
  const double bulb_u = c.u(0.49), bulb_v = c.v(0.14, geom::lamp.hi.z), r = 0.085;
  const double rv = r * v_per_y * view_height_;
  light = unite(light,
                {float(bulb_u - r * width_), float(bulb_v - rv), float(bulb_u + r * width_), float(bulb_v + rv)});
  out[int(Object::light)] = clip(light);
  PixelBox block = clip(project({{blk.x - h, blk.y - h, blk.z - h}, {blk.x + h, blk.y + h, blk.z + h}}));
  block.visible = block_seen(w);
  out[int(Object::blue_block)] = block;
  return out;
}

}  // namespace victor::toyworld
