// A labelled matrix picture (the Table 4 heat map): one coloured box per cell with its text.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace hopperflow::render {

struct HeatMap {
  std::string title;
  std::string row_label, column_label;
  std::vector<std::string> rows, columns;               // labels
  std::vector<std::vector<std::string>> text;           // [row][column]
  std::vector<std::vector<std::array<double, 3>>> rgb;  // [row][column], components in [0, 1]
  std::vector<std::pair<std::string, std::array<double, 3>>> legend;
};

void write_heatmap_png(const HeatMap& map, const std::string& path);

}  // namespace hopperflow::render
