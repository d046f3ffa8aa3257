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

// The range widened to whole ticks. A span under a billionth of the values' size (one value, or
// two a rounding apart) is widened around its middle first: ticks finer than that would be finer
// than the doubles, and stepping through them would never reach the end.
void expand(Range& r) {
  if (r.lo > r.hi) r.lo = 0.0, r.hi = 1.0;  // no data
  const double size = std::max(std::abs(r.lo), std::abs(r.hi));
  if (!(r.hi - r.lo > 1e-9 * size)) {
    const double middle = r.lo + 0.5 * (r.hi - r.lo), half = std::max(1.0, 1e-6 * size);
    r.lo = middle - half, r.hi = middle + half;
  }
  const double step = tick_step(r.hi - r.lo, 6);
  r.lo = std::floor(r.lo / step) * step;
  r.hi = std::ceil(r.hi / step) * step;
}

// The ticks of an expanded range, lo + k step (at most a few dozen).
std::vector<double> ticks_of(const Range& r) {
  const double step = tick_step(r.hi - r.lo, 6);
  std::vector<double> ticks;
  for (int k = 0; k <= 50; ++k) {
    const double v = r.lo + k * step;
    if (!(v <= r.hi + step * 1e-6)) break;
    ticks.push_back(v);
  }
  return ticks;
}

std::string tick_label(double v, double step) {
  char buf[32];
  const int digits = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  std::snprintf(buf, sizeof buf, "%.*f", digits, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

// Where the plot goes on the image: the frame in pixels and the data ranges of its horizontal
// and vertical screen axes (x and y, or y and x with swap_axes).
struct Frame {
  double left, right, top, bottom;
  Range rx, ry;
  double sx(double v) const { return left + (v - rx.lo) / (rx.hi - rx.lo) * (right - left); }
  double sy(double v) const { return bottom - (v - ry.lo) / (ry.hi - ry.lo) * (bottom - top); }
};

// The frame of a plot: margins for the tick labels, axis labels and title; the data ranges
// widened to whole ticks.
Frame frame_of(const LinePlot& plot) {
  Range rx, ry;
  for (const Series& s : plot.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      rx.add(plot.swap_axes ? s.y[i] : s.x[i]);
      ry.add(plot.swap_axes ? s.x[i] : s.y[i]);
    }
  expand(rx);
  expand(ry);
  return {90, plot.width - 30.0, 50, plot.height - 70.0, rx, ry};
}

// Grid lines, tick labels below and left of the frame.
void draw_grid(cairo_t* cr, const Frame& f) {
  cairo_set_font_size(cr, 13);
  cairo_text_extents_t ext;
  const double hstep = tick_step(f.rx.hi - f.rx.lo, 6), vstep = tick_step(f.ry.hi - f.ry.lo, 6);
  for (double v : ticks_of(f.rx)) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, f.sx(v), f.top);
    cairo_line_to(cr, f.sx(v), f.bottom);
    cairo_stroke(cr);
    const std::string t = tick_label(v, hstep);
    cairo_text_extents(cr, t.c_str(), &ext);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, f.sx(v) - ext.width / 2, f.bottom + 20);
    cairo_show_text(cr, t.c_str());
  }
  for (double v : ticks_of(f.ry)) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, f.left, f.sy(v));
    cairo_line_to(cr, f.right, f.sy(v));
    cairo_stroke(cr);
    const std::string t = tick_label(v, vstep);
    cairo_text_extents(cr, t.c_str(), &ext);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, f.left - ext.width - 8, f.sy(v) + ext.height / 2);
    cairo_show_text(cr, t.c_str());
  }
}

// Zero lines where the ranges span zero, then the frame (leaves the line width at 1).
void draw_frame(cairo_t* cr, const Frame& f) {
  cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
  cairo_set_line_width(cr, 1.0);
  if (f.rx.lo < 0 && f.rx.hi > 0)
    cairo_move_to(cr, f.sx(0), f.top), cairo_line_to(cr, f.sx(0), f.bottom);
  if (f.ry.lo < 0 && f.ry.hi > 0)
    cairo_move_to(cr, f.left, f.sy(0)), cairo_line_to(cr, f.right, f.sy(0));
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
  cairo_stroke(cr);
}

// Axis labels (the vertical one rotated) and the title.
void draw_labels(cairo_t* cr, const LinePlot& plot, const Frame& f) {
  const std::string& hlabel = plot.swap_axes ? plot.y_label : plot.x_label;
  const std::string& vlabel = plot.swap_axes ? plot.x_label : plot.y_label;
  cairo_text_extents_t ext;
  cairo_set_font_size(cr, 15);
  cairo_text_extents(cr, hlabel.c_str(), &ext);
  cairo_move_to(cr, (f.left + f.right) / 2 - ext.width / 2, plot.height - 25.0);
  cairo_show_text(cr, hlabel.c_str());
  cairo_text_extents(cr, vlabel.c_str(), &ext);
  cairo_save(cr);
  cairo_move_to(cr, 28, (f.top + f.bottom) / 2 + ext.width / 2);
  cairo_rotate(cr, -M_PI / 2);
  cairo_show_text(cr, vlabel.c_str());
  cairo_restore(cr);
  cairo_set_font_size(cr, 17);
  cairo_text_extents(cr, plot.title.c_str(), &ext);
  cairo_move_to(cr, (f.left + f.right) / 2 - ext.width / 2, 30);
  cairo_show_text(cr, plot.title.c_str());
}

// The series' colour and dash pattern as the pen.
void set_pen(cairo_t* cr, const Series& s) {
  cairo_set_source_rgb(cr, s.rgb[0], s.rgb[1], s.rgb[2]);
  const double dash[] = {8.0, 5.0};
  cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
}

// One series: dots, or a line broken where a point is not finite.
void draw_one_series(cairo_t* cr, const LinePlot& plot, const Frame& f, const Series& s) {
  set_pen(cr, s);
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
      cairo_arc(cr, f.sx(h), f.sy(v), s.marker, 0.0, 2.0 * std::numbers::pi);
      cairo_fill(cr);
      continue;
    }
    if (pen_down)
      cairo_line_to(cr, f.sx(h), f.sy(v));
    else
      cairo_move_to(cr, f.sx(h), f.sy(v));
    pen_down = true;
  }
  cairo_stroke(cr);
}

// Every series, clipped to the frame (the clip, width and dash restored after).
void draw_series(cairo_t* cr, const LinePlot& plot, const Frame& f) {
  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
  cairo_clip(cr);
  cairo_set_line_width(cr, 2.0);
  for (const Series& s : plot.series) draw_one_series(cr, plot, f, s);
  cairo_restore(cr);
}

// Legend, top right inside the frame.
void draw_legend(cairo_t* cr, const LinePlot& plot, const Frame& f) {
  cairo_set_font_size(cr, 13);
  double ly = f.top + 20;
  for (const Series& s : plot.series) {
    if (s.label.empty()) continue;  // a series that shares another's legend entry
    set_pen(cr, s);
    if (s.marker > 0.0) {
      cairo_arc(cr, f.right - 175, ly - 4, s.marker, 0.0, 2.0 * std::numbers::pi);
      cairo_fill(cr);
    } else {
      cairo_move_to(cr, f.right - 190, ly - 4);
      cairo_line_to(cr, f.right - 160, ly - 4);
      cairo_stroke(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, f.right - 152, ly);
    cairo_show_text(cr, s.label.c_str());
    ly += 18;
  }
}

}  // namespace

std::vector<double> axis_ticks(double lo, double hi) {
  Range r{lo, hi};
  expand(r);
  return ticks_of(r);
}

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
  const Frame f = frame_of(plot);
  cairo_surface_t* surface =
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, plot.width, plot.height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  draw_grid(cr, f);
  draw_frame(cr, f);
  draw_labels(cr, plot, f);
  draw_series(cr, plot, f);
  draw_legend(cr, plot, f);
  finish_png(cr, surface, path);
}

}  // namespace hopperflow::render
