#include "render/heatmap.hpp"

#include <cairo.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "render/png.hpp"

namespace hopperflow::render {

void write_heatmap_png(const HeatMap& m, const std::string& path) {
  const int cw = 150, ch = 60, left = 110, top = 80;
  const int width = left + cw * static_cast<int>(m.columns.size()) + 30;
  const int height =
      top + ch * static_cast<int>(m.rows.size()) + 40 + 22 * static_cast<int>(m.legend.size());
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_text_extents_t ext;
  auto centred = [&](const std::string& t, double x, double y) {
    cairo_text_extents(cr, t.c_str(), &ext);
    cairo_move_to(cr, x - ext.width / 2 - ext.x_bearing, y - ext.height / 2 - ext.y_bearing);
    cairo_show_text(cr, t.c_str());
  };
  // A cell's text: one line if it fits the box, else two (split at the first " (", or at the
  // space nearest the middle), each shrunk until it fits.
  auto cell_text = [&](const std::string& t, double x, double y) {
    const double room = cw - 12;
    cairo_text_extents(cr, t.c_str(), &ext);
    if (ext.width <= room) return centred(t, x, y);
    std::size_t cut = t.find(" (");
    if (cut == std::string::npos) {
      for (std::size_t i = 0; i < t.size(); ++i)
        if (t[i] == ' ' &&
            (cut == std::string::npos || std::abs(static_cast<double>(i) - t.size() / 2.0) <
                                             std::abs(static_cast<double>(cut) - t.size() / 2.0)))
          cut = i;
    }
    const std::string lines[2] = {cut == std::string::npos ? t : t.substr(0, cut),
                                  cut == std::string::npos ? "" : t.substr(cut + 1)};
    for (int k = 0; k < 2; ++k) {
      double size = 13;
      cairo_set_font_size(cr, size);
      cairo_text_extents(cr, lines[k].c_str(), &ext);
      while (ext.width > room && size > 7) {
        cairo_set_font_size(cr, size -= 0.5);
        cairo_text_extents(cr, lines[k].c_str(), &ext);
      }
      centred(lines[k], x, y + (k == 0 ? -9.0 : 9.0));
    }
    cairo_set_font_size(cr, 13);
  };
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 16);
  cairo_move_to(cr, 10, 24);
  cairo_show_text(cr, m.title.c_str());
  cairo_set_font_size(cr, 13);
  centred(m.column_label, left + cw * m.columns.size() / 2.0, 45);
  centred(m.row_label, 40, top - 15);
  for (std::size_t c = 0; c < m.columns.size(); ++c)
    centred(m.columns[c], left + cw * (c + 0.5), top - 15);
  for (std::size_t r = 0; r < m.rows.size(); ++r) {
    centred(m.rows[r], 55, top + ch * (r + 0.5));
    for (std::size_t c = 0; c < m.columns.size(); ++c) {
      const auto& col = m.rgb[r][c];
      cairo_rectangle(cr, left + cw * c + 2, top + ch * r + 2, cw - 4, ch - 4);
      cairo_set_source_rgb(cr, col[0], col[1], col[2]);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cell_text(m.text[r][c], left + cw * (c + 0.5), top + ch * (r + 0.5));
    }
  }
  double y = top + ch * m.rows.size() + 30.0;
  for (const auto& [label, col] : m.legend) {
    cairo_rectangle(cr, left, y - 12, 16, 14);
    cairo_set_source_rgb(cr, col[0], col[1], col[2]);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, left + 24, y);
    cairo_show_text(cr, label.c_str());
    y += 22;
  }
  finish_png(cr, surface, path);
}

}  // namespace hopperflow::render
