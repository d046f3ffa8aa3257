// A small line chart written as PNG: axes with ticks, labelled series, a legend.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace hopperflow::render {

struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  std::array<double, 3> rgb{0.0, 0.0, 0.0};  // colour, components in [0, 1]
  bool dashed = false;
  double marker = 0.0;  // > 0: draw each point as a dot of this radius (px) and no line
};

struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  bool swap_axes = false;  // draw x vertically (e.g. height up the hopper) and y horizontally
  int width = 900;         // px
  int height = 650;        // px
};

// Writes the plot to `path` as PNG; throws std::runtime_error if it cannot.
void write_png(const LinePlot& plot, const std::string& path);

// The tick values of an axis whose data run from lo to hi: 1, 2 or 5 times a power of ten apart,
// about six of them, the first at or below lo and the last at or above hi. Data of one value, or
// of values a rounding apart, get ticks around that value; no data (lo > hi) get 0 to 1.
std::vector<double> axis_ticks(double lo, double hi);

// Distinct colours for up to eight series.
std::array<double, 3> palette(std::size_t i);

}  // namespace hopperflow::render
