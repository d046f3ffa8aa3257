#include "render/line_plot.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "render/png.hpp"

namespace hopperflow::render {
namespace {

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
};

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `n` ticks over the span.
double tick_step(double span, int n) {
  const double raw = span / n;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p) return m * p;
  return 10.0 * p;
}

void expand(Range& r) {
  if (!(r.hi > r.lo)) r.lo -= 1.0, r.hi += 1.0;
  const double step = tick_step(r.hi - r.lo, 6);
  r.lo = std::floor(r.lo / step) * step;
  r.hi = std::ceil(r.hi / step) * step;
}

std::string tick_label(double v, double step) {
  char buf[32];
  const int digits = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  std::snprintf(buf, sizeof buf, "%.*f", digits, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

}  // namespace

std::array<double, 3> palette(std::size_t i) {
  static const std::array<std::array<double, 3>, 8> colours{{{0.00, 0.00, 0.00},
                                                             {0.85, 0.10, 0.10},
                                                             {0.10, 0.35, 0.85},
                                                             {0.10, 0.60, 0.20},
                                                             {0.80, 0.45, 0.00},
                                                             {0.55, 0.20, 0.70},
                                                             {0.00, 0.60, 0.65},
                                                             {0.50, 0.50, 0.50}}};
  return colours[i % colours.size()];
}

void write_png(const LinePlot& plot, const std::string& path) {
  Range rx, ry;  // data ranges of the horizontal and vertical screen axes
  for (const Series& s : plot.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      rx.add(plot.swap_axes ? s.y[i] : s.x[i]);
      ry.add(plot.swap_axes ? s.x[i] : s.y[i]);
    }
  expand(rx);
  expand(ry);
  const std::string& hlabel = plot.swap_axes ? plot.y_label : plot.x_label;
  const std::string& vlabel = plot.swap_axes ? plot.x_label : plot.y_label;

  cairo_surface_t* surface =
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, plot.width, plot.height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

  const double left = 90, right = plot.width - 30.0, top = 50, bottom = plot.height - 70.0;
  auto sx = [&](double v) { return left + (v - rx.lo) / (rx.hi - rx.lo) * (right - left); };
  auto sy = [&](double v) { return bottom - (v - ry.lo) / (ry.hi - ry.lo) * (bottom - top); };

  // Grid, ticks and tick labels.
  cairo_set_font_size(cr, 13);
  cairo_text_extents_t ext;
  const double hstep = tick_step(rx.hi - rx.lo, 6), vstep = tick_step(ry.hi - ry.lo, 6);
  for (double v = rx.lo; v <= rx.hi + hstep * 1e-6; v += hstep) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, sx(v), top);
    cairo_line_to(cr, sx(v), bottom);
    cairo_stroke(cr);
    const std::string t = tick_label(v, hstep);
    cairo_text_extents(cr, t.c_str(), &ext);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, sx(v) - ext.width / 2, bottom + 20);
    cairo_show_text(cr, t.c_str());
  }
  for (double v = ry.lo; v <= ry.hi + vstep * 1e-6; v += vstep) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, left, sy(v));
    cairo_line_to(cr, right, sy(v));
    cairo_stroke(cr);
    const std::string t = tick_label(v, vstep);
    cairo_text_extents(cr, t.c_str(), &ext);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, left - ext.width - 8, sy(v) + ext.height / 2);
    cairo_show_text(cr, t.c_str());
  }
  // Zero lines, then the frame.
  cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
  cairo_set_line_width(cr, 1.0);
  if (rx.lo < 0 && rx.hi > 0) cairo_move_to(cr, sx(0), top), cairo_line_to(cr, sx(0), bottom);
  if (ry.lo < 0 && ry.hi > 0) cairo_move_to(cr, left, sy(0)), cairo_line_to(cr, right, sy(0));
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_stroke(cr);

  // Axis labels and title.
  cairo_set_font_size(cr, 15);
  cairo_text_extents(cr, hlabel.c_str(), &ext);
  cairo_move_to(cr, (left + right) / 2 - ext.width / 2, plot.height - 25.0);
  cairo_show_text(cr, hlabel.c_str());
  cairo_text_extents(cr, vlabel.c_str(), &ext);
  cairo_save(cr);
  cairo_move_to(cr, 28, (top + bottom) / 2 + ext.width / 2);
  cairo_rotate(cr, -M_PI / 2);
  cairo_show_text(cr, vlabel.c_str());
  cairo_restore(cr);
  cairo_set_font_size(cr, 17);
  cairo_text_extents(cr, plot.title.c_str(), &ext);
  cairo_move_to(cr, (left + right) / 2 - ext.width / 2, 30);
  cairo_show_text(cr, plot.title.c_str());

  // Series, clipped to the frame.
  cairo_save(cr);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_clip(cr);
  cairo_set_line_width(cr, 2.0);
  for (const Series& s : plot.series) {
    cairo_set_source_rgb(cr, s.rgb[0], s.rgb[1], s.rgb[2]);
    const double dash[] = {8.0, 5.0};
    cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
    bool pen_down = false;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double h = plot.swap_axes ? s.y[i] : s.x[i];
      const double v = plot.swap_axes ? s.x[i] : s.y[i];
      if (!std::isfinite(h) || !std::isfinite(v)) {
        pen_down = false;
        continue;
      }
      if (s.marker > 0.0) {
        cairo_new_sub_path(cr);
        cairo_arc(cr, sx(h), sy(v), s.marker, 0.0, 2.0 * std::numbers::pi);
        cairo_fill(cr);
        continue;
      }
      if (pen_down)
        cairo_line_to(cr, sx(h), sy(v));
      else
        cairo_move_to(cr, sx(h), sy(v));
      pen_down = true;
    }
    cairo_stroke(cr);
  }
  cairo_restore(cr);

  // Legend, top right inside the frame.
  cairo_set_font_size(cr, 13);
  double ly = top + 20;
  for (const Series& s : plot.series) {
    if (s.label.empty()) continue;  // a series that shares another's legend entry
    cairo_set_source_rgb(cr, s.rgb[0], s.rgb[1], s.rgb[2]);
    const double dash[] = {8.0, 5.0};
    cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
    if (s.marker > 0.0) {
      cairo_arc(cr, right - 175, ly - 4, s.marker, 0.0, 2.0 * std::numbers::pi);
      cairo_fill(cr);
    } else {
      cairo_move_to(cr, right - 190, ly - 4);
      cairo_line_to(cr, right - 160, ly - 4);
      cairo_stroke(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, right - 152, ly);
    cairo_show_text(cr, s.label.c_str());
    ly += 18;
  }

  finish_png(cr, surface, path);
}

}  // namespace hopperflow::render
