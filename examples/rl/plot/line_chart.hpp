// Line charts for paper figures: axes with nice ticks, grid, titles, a legend placed where the
// data is not, and shaded mean ± std bands for learning curves; several charts form a figure.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "canvas.hpp"

namespace victor::rl::plot {

// A colour-blind-friendly categorical palette: the eight Okabe–Ito colours, then four of Paul Tol's schemes
// (indigo, olive, wine, green), so that the experiment's 11 rewards draw in 11 colours.
inline constexpr std::size_t palette_size = 12;
inline Color palette(std::size_t i) {
  static constexpr std::array<Color, palette_size> colours = {
      {{0.00f, 0.45f, 0.70f}, {0.84f, 0.37f, 0.00f}, {0.00f, 0.62f, 0.45f}, {0.80f, 0.47f, 0.65f},
       {0.90f, 0.62f, 0.00f}, {0.34f, 0.71f, 0.91f}, {0.10f, 0.10f, 0.10f}, {0.94f, 0.89f, 0.26f},
       {0.20f, 0.13f, 0.53f}, {0.60f, 0.60f, 0.20f}, {0.53f, 0.13f, 0.33f}, {0.07f, 0.47f, 0.20f}}};
  return colours[i % colours.size()];
}

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> std;      // optional: a band y ± std is shaded under the line
  std::optional<Color> colour;  // default: the palette colour of the series' index
  bool dashed = false;
};

struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::optional<double> y_min, y_max, x_min, x_max;  // default: the data's range, padded
  bool legend = true;
};

struct Figure {
  std::string title;
  std::vector<Chart> charts;
  int columns = 1;
  int panel_width = 640, panel_height = 440;
};

namespace detail {

// Tick spacing of 1, 2 or 5 times a power of ten giving about `target` intervals.
inline double nice_step(double range, int target) {
  const double raw = range / target, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

inline std::string tick_label(double v, double step) {
  char buf[32];
  const double a = std::abs(v);
  if (a != 0 && (a >= 1e6 || step >= 1e4)) {
    // Large budgets (environment steps) read better as 100k / 1.5M.
    if (a >= 1e6) std::snprintf(buf, sizeof buf, "%gM", v / 1e6);
    else std::snprintf(buf, sizeof buf, "%gk", v / 1e3);
  } else {
    const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
    std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  }
  return buf;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  void settle(std::optional<double> fixed_lo, std::optional<double> fixed_hi, double pad) {
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    if (hi - lo < 1e-12) lo -= 0.5, hi += 0.5;
    const double p = pad * (hi - lo);
    lo = fixed_lo ? *fixed_lo : lo - p;
    hi = fixed_hi ? *fixed_hi : hi + p;
  }
};

}  // namespace detail

// The largest scale up to `scale` at which `text` fits in `width` pixels.
inline float fitting_scale(const std::string& text, float scale, float width) {
  const float at_one = Canvas::text_width(text, 1);
  return at_one > 0 ? std::max(1.f, std::min(scale, width / at_one)) : scale;
}

// Draws one chart into the rectangle [x0, x0+w) × [y0, y0+h) of the canvas.
inline void draw_chart(Canvas& cv, float x0, float y0, float w, float h, const Chart& chart) {
  constexpr float tick_scale = 2, label_scale = 2, title_scale = 2.5f;
  const float legend_scale = chart.series.size() > 4 ? 1.5f : 2.f;  // long legends cover less of the data
  detail::Range xr, yr;
  for (const auto& s : chart.series)
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      xr.add(s.x[i]);
      const double sd = i < s.std.size() ? s.std[i] : 0;
      yr.add(s.y[i] - sd), yr.add(s.y[i] + sd);
    }
  xr.settle(chart.x_min, chart.x_max, 0.0);
  yr.settle(chart.y_min, chart.y_max, 0.05);
  const double ystep = detail::nice_step(yr.hi - yr.lo, 5), xstep = detail::nice_step(xr.hi - xr.lo, 5);

  // Plot area: room on the left for tick labels and the vertical axis label.
  float widest_tick = 0;
  for (double v = std::ceil(yr.lo / ystep - 1e-9) * ystep; v <= yr.hi + 1e-9 * ystep; v += ystep)
    widest_tick = std::max(widest_tick, Canvas::text_width(detail::tick_label(v, ystep), tick_scale));
  const float left = x0 + 14 + Canvas::text_height(label_scale) + 10 + widest_tick + 8;
  const float right = x0 + w - 12 - 0.5f * Canvas::text_width(detail::tick_label(xr.hi, xstep), tick_scale);
  const float top = y0 + 14 + (chart.title.empty() ? 0 : Canvas::text_height(title_scale) + 12);
  const float bottom = y0 + h - 14 - Canvas::text_height(label_scale) - 12 - Canvas::text_height(tick_scale) - 8;
  auto px = [&](double x) { return static_cast<float>(left + (x - xr.lo) / (xr.hi - xr.lo) * (right - left)); };
  auto py = [&](double y) { return static_cast<float>(bottom - (y - yr.lo) / (yr.hi - yr.lo) * (bottom - top)); };

  // Grid and ticks.
  for (double v = std::ceil(yr.lo / ystep - 1e-9) * ystep; v <= yr.hi + 1e-9 * ystep; v += ystep) {
    const float y = py(v);
    cv.line(left, y, right, y, 1, light_grey);
    cv.line(left - 5, y, left, y, 1.5f, black);
    cv.text(left - 8, y - Canvas::text_height(tick_scale) / 2, detail::tick_label(v, ystep), tick_scale, black,
            Align::right);
  }
  for (double v = std::ceil(xr.lo / xstep - 1e-9) * xstep; v <= xr.hi + 1e-9 * xstep; v += xstep) {
    const float x = px(v);
    cv.line(x, top, x, bottom, 1, light_grey);
    cv.line(x, bottom, x, bottom + 5, 1.5f, black);
    cv.text(x, bottom + 8, detail::tick_label(v, xstep), tick_scale, black, Align::centre);
  }

  // Bands first so that every line stays visible on top of every band.
  auto colour_of = [&](std::size_t i) { return chart.series[i].colour.value_or(palette(i)); };
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const auto& s = chart.series[i];
    if (s.std.empty()) continue;
    std::vector<float> xs, ys;
    const std::size_t n = std::min({s.x.size(), s.y.size(), s.std.size()});
    for (std::size_t k = 0; k < n; ++k) xs.push_back(px(s.x[k])), ys.push_back(py(std::min(yr.hi, s.y[k] + s.std[k])));
    for (std::size_t k = n; k-- > 0;) xs.push_back(px(s.x[k])), ys.push_back(py(std::max(yr.lo, s.y[k] - s.std[k])));
    cv.fill_polygon(xs, ys, colour_of(i), 0.2f);
  }
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const auto& s = chart.series[i];
    std::vector<float> xs, ys;
    for (std::size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k)
      xs.push_back(px(std::clamp(s.x[k], xr.lo, xr.hi))), ys.push_back(py(std::clamp(s.y[k], yr.lo, yr.hi)));
    cv.polyline(xs, ys, 2.5f, colour_of(i), s.dashed ? 8.f : 0.f);
  }
  cv.stroke_rect(left, top, right, bottom, 1.5f, black);

  // Titles.
  if (!chart.title.empty())
    cv.text(x0 + w / 2, y0 + 12, chart.title, fitting_scale(chart.title, title_scale, w - 8), black, Align::centre);
  cv.text((left + right) / 2, y0 + h - 12 - Canvas::text_height(label_scale), chart.x_label, label_scale, black,
          Align::centre);
  cv.text_vertical(x0 + 12, (top + bottom) / 2, chart.y_label, label_scale, black);

  // Legend in the plot corner that covers the fewest data points.
  std::vector<const Series*> shown;
  for (const auto& s : chart.series)
    if (!s.label.empty()) shown.push_back(&s);
  if (!chart.legend || shown.empty()) return;
  const float row = Canvas::text_height(legend_scale) + 6, swatch = 26;
  float lw = 0;
  for (const auto* s : shown) lw = std::max(lw, Canvas::text_width(s->label, legend_scale));
  lw += swatch + 24;
  const float lh = row * static_cast<float>(shown.size()) + 8;
  std::array<std::array<float, 2>, 4> corners = {{{right - lw - 8, top + 8}, {left + 8, top + 8},
                                                  {right - lw - 8, bottom - lh - 8}, {left + 8, bottom - lh - 8}}};
  std::size_t best = 0, best_hits = std::numeric_limits<std::size_t>::max();
  for (std::size_t c = 0; c < corners.size(); ++c) {
    std::size_t hits = 0;
    for (const auto& s : chart.series)
      for (std::size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) {
        const float x = px(s.x[k]), y = py(s.y[k]);
        hits += x >= corners[c][0] && x <= corners[c][0] + lw && y >= corners[c][1] && y <= corners[c][1] + lh;
      }
    if (hits < best_hits) best = c, best_hits = hits;
  }
  const float lx = corners[best][0], ly = corners[best][1];
  cv.fill_rect(lx, ly, lx + lw, ly + lh, white, 0.9f);
  cv.stroke_rect(lx, ly, lx + lw, ly + lh, 1, grey);
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const float cy = ly + 4 + row * static_cast<float>(i) + row / 2;
    const std::size_t index = static_cast<std::size_t>(shown[i] - chart.series.data());
    std::vector<float> xs = {lx + 8, lx + 8 + swatch}, ys = {cy, cy};
    cv.polyline(xs, ys, 3, colour_of(index), shown[i]->dashed ? 6.f : 0.f);
    cv.text(lx + swatch + 16, cy - Canvas::text_height(legend_scale) / 2, shown[i]->label, legend_scale, black);
  }
}

// Lays the charts out on a grid under the figure title and writes the PNG.
inline void write_figure_png(const std::string& path, const Figure& fig) {
  const int cols = std::max(1, std::min<int>(fig.columns, static_cast<int>(std::max<std::size_t>(1, fig.charts.size()))));
  const int rows = static_cast<int>((fig.charts.size() + cols - 1) / cols);
  const float title_h = fig.title.empty() ? 0.f : Canvas::text_height(3) + 24;
  Canvas cv(cols * fig.panel_width, std::max(1, rows) * fig.panel_height + static_cast<int>(title_h));
  if (!fig.title.empty())
    cv.text(cv.width() / 2.f, 14, fig.title, fitting_scale(fig.title, 3, cv.width() - 16.f), black, Align::centre);
  for (std::size_t i = 0; i < fig.charts.size(); ++i) {
    const int c = static_cast<int>(i) % cols, r = static_cast<int>(i) / cols;
    draw_chart(cv, static_cast<float>(c * fig.panel_width), title_h + static_cast<float>(r * fig.panel_height),
               static_cast<float>(fig.panel_width), static_cast<float>(fig.panel_height), fig.charts[i]);
  }
  cv.write_png(path);
}

inline void write_chart_png(const std::string& path, const Chart& chart, int width = 800, int height = 540) {
  write_figure_png(path, Figure{"", {chart}, 1, width, height});
}

}  // namespace victor::rl::plot
