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

// Distinct colours for up to eight series.
std::array<double, 3> palette(std::size_t i);

}  // namespace hopperflow::render
