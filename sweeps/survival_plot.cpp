// The first-break curves of a cell as a picture (table.hpp, write_curves): P(first break within T
// of vibration) = 1 - S(T) of each frequency's Kaplan-Meier curve, a step line per frequency with
// its band dashed.
#include <algorithm>
#include <array>
#include <stdexcept>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "render/line_plot.hpp"
#include "sweeps/table.hpp"

namespace hopperflow::sweeps {
namespace {

// A step function through (t[i], v[i]) from (0, v0) to t_last, as line points.
render::Series steps(std::string label, const std::vector<double>& t, const std::vector<double>& v,
                     double v0, double t_last, std::array<double, 3> rgb, bool dashed) {
  render::Series s{std::move(label), {0.0}, {v0}, rgb, dashed};
  double previous = v0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    s.x.push_back(t[i]), s.y.push_back(previous);
    s.x.push_back(t[i]), s.y.push_back(v[i]);
    previous = v[i];
  }
  s.x.push_back(std::max(t_last, t.empty() ? 0.0 : t.back())), s.y.push_back(previous);
  return s;
}

}  // namespace

void write_first_break_plot(const std::map<double, SurvivalCurve>& curves, double t_last,
                            double confidence, const std::string& title, const std::string& file) {
  // Frequencies low to high from light to dark blue-green (viridis-like ramp).
  const std::array<std::array<double, 3>, 2> ends{{{0.99, 0.77, 0.15}, {0.15, 0.20, 0.50}}};
  render::LinePlot plot;
  plot.title = title;
  plot.x_label = "T, time after vibration starts (s)";
  plot.y_label = "P(first break within T)";
  std::size_t k = 0;
  for (const auto& [f, c] : curves) {
    const double a = curves.size() > 1 ? static_cast<double>(k++) / (curves.size() - 1) : 1.0;
    std::array<double, 3> rgb{};
    for (int i = 0; i < 3; ++i) rgb[i] = (1.0 - a) * ends[0][i] + a * ends[1][i];
    std::vector<double> p(c.s.size()), lo(c.s.size()), hi(c.s.size());
    for (std::size_t i = 0; i < c.s.size(); ++i)
      p[i] = 1.0 - c.s[i], lo[i] = 1.0 - c.hi[i], hi[i] = 1.0 - c.lo[i];
    plot.series.push_back(steps(format_number(f) + " Hz (" + std::to_string(c.events) + "/" +
                                    std::to_string(c.at_risk) + " broke)",
                                c.t, p, 0.0, t_last, rgb, false));
    plot.series.push_back(steps(k == 1 ? format_number(100.0 * confidence) + " % bands" : "", c.t,
                                lo, 0.0, t_last, rgb, true));
    plot.series.push_back(steps("", c.t, hi, 0.0, t_last, rgb, true));
  }
  try {
    render::write_png(plot, file);
  } catch (const std::runtime_error& e) {
    throw InputError("--curves", e.what());
  }
}

}  // namespace hopperflow::sweeps
