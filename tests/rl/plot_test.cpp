// Tests for the figure writer: charts come out as valid PNGs of the asked size with drawn content.
#include <catch2/catch.hpp>

#include <stb/stb_image.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "plot/line_chart.hpp"
#include "rewards/zoo.hpp"

namespace plot = victor::rl::plot;
namespace rl = victor::rl;

namespace {

struct Decoded {
  int w = 0, h = 0;
  std::unique_ptr<unsigned char, void (*)(void*)> pixels{nullptr, stbi_image_free};
};

Decoded decode(const std::string& path) {
  Decoded d;
  int channels = 0;
  d.pixels.reset(stbi_load(path.c_str(), &d.w, &d.h, &channels, 3));
  return d;
}

// Counts the pixels of roughly the given colour.
std::size_t count_colour(const Decoded& d, plot::Color c, int tolerance = 40) {
  std::size_t n = 0;
  for (int i = 0; i < d.w * d.h; ++i) {
    const unsigned char* p = d.pixels.get() + 3 * i;
    if (std::abs(p[0] - c.r * 255) < tolerance && std::abs(p[1] - c.g * 255) < tolerance &&
        std::abs(p[2] - c.b * 255) < tolerance)
      ++n;
  }
  return n;
}

std::string temp_png(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("victor_rl_" + name + ".png")).string();
}

}  // namespace

TEST_CASE("a learning-curve figure decodes as a PNG with lines, bands and text", "[plot]") {
  plot::Figure fig;
  fig.title = "Learning curves";
  fig.columns = 2;
  for (int panel = 0; panel < 3; ++panel) {
    plot::Chart c;
    c.title = "task " + std::to_string(panel);
    c.x_label = "environment steps";
    c.y_label = "success rate";
    plot::Series s;
    s.label = "victor";
    for (int i = 0; i <= 20; ++i) {
      s.x.push_back(i * 1000.0);
      s.y.push_back(i / 20.0);
      s.std.push_back(0.1);
    }
    c.series.push_back(s);
    fig.charts.push_back(c);
  }
  const auto path = temp_png("curves");
  plot::write_figure_png(path, fig);
  const Decoded d = decode(path);
  REQUIRE(d.pixels);
  CHECK(d.w == 2 * fig.panel_width);
  CHECK(d.h > 2 * fig.panel_height);  // two rows of panels plus the title
  CHECK(count_colour(d, plot::palette(0), 20) > 1000);  // the three lines
  CHECK(count_colour(d, plot::black, 60) > 2000);       // axes, ticks and text
  CHECK(count_colour(d, plot::white, 3) > d.w * d.h / 2);  // mostly background
  std::filesystem::remove(path);
}

TEST_CASE("tick steps are 1, 2 or 5 times a power of ten", "[plot]") {
  CHECK(plot::detail::nice_step(1.0, 5) == Approx(0.2));
  CHECK(plot::detail::nice_step(500000.0, 5) == Approx(100000.0));
  CHECK(plot::detail::nice_step(36.0 * 4, 5) == Approx(20.0));
  CHECK(plot::detail::tick_label(200000, 50000) == "200k");
  CHECK(plot::detail::tick_label(0.4, 0.2) == "0.4");
}

TEST_CASE("empty and degenerate charts still draw", "[plot]") {
  const auto path = temp_png("empty");
  plot::Chart c;
  c.series.push_back(plot::Series{"flat", {0, 1, 2}, {3, 3, 3}, {}, {}, true});
  plot::write_chart_png(path, c, 300, 200);
  CHECK(decode(path).w == 300);
  plot::write_chart_png(path, plot::Chart{}, 300, 200);
  CHECK(decode(path).h == 200);
  std::filesystem::remove(path);
}

TEST_CASE("an unwritable path or a bad size gives a clear victor::error", "[plot]") {
  CHECK_THROWS_AS(plot::write_chart_png("/nonexistent-dir/x.png", plot::Chart{}, 100, 100), victor::io_error);
  CHECK_THROWS_AS(plot::Canvas(0, 10), victor::shape_error);
}

// The experiment names 11 rewards; each draws in a colour of its own, none near another or the white background.
TEST_CASE("the palette's colours are distinct for every reward of the experiment", "[plot]") {
  const std::size_t rewards = rl::reward_names().size();
  REQUIRE(plot::palette_size >= rewards);
  auto distance = [](plot::Color a, plot::Color b) {
    return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
  };
  for (std::size_t i = 0; i < rewards; ++i) {
    CHECK(distance(plot::palette(i), plot::white) > 0.3f);
    for (std::size_t j = 0; j < i; ++j) {
      INFO(i << " and " << j);
      CHECK(distance(plot::palette(i), plot::palette(j)) > 0.3f);
    }
  }
  CHECK(distance(plot::palette(plot::palette_size), plot::palette(0)) == 0);  // then it wraps round
}
