#include "dem/scene.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "common/wedge_fill.hpp"

namespace hopperflow::dem {
namespace {

void require(bool ok, const char* field, const std::string& rule) {
  if (!ok) throw InputError(field, rule);
}

void positive(double v, const char* field, const char* unit) {
  require(std::isfinite(v) && v > 0.0, field,
          std::string("must be > 0 ") + unit + ", got " + format_number(v));
}

void non_negative(double v, const char* field, const char* unit) {
  require(std::isfinite(v) && v >= 0.0, field,
          std::string("must be >= 0 ") + unit + ", got " + format_number(v));
}

}  // namespace

SpringDashpot spring_dashpot(double k_n, double c_n, double m_eff) {
  SpringDashpot s;
  s.omega0 = std::sqrt(k_n / m_eff);
  s.zeta = c_n / (2.0 * std::sqrt(k_n * m_eff));
  if (s.zeta < 1.0) {
    const double omega_d = s.omega0 * std::sqrt(1.0 - s.zeta * s.zeta);
    s.contact_time = std::numbers::pi / omega_d;
    s.restitution = std::exp(-s.zeta * std::numbers::pi / std::sqrt(1.0 - s.zeta * s.zeta));
  }
  return s;
}

const char* to_string(FillPlacement p) {
  return p == FillPlacement::heap ? "heap" : "top";
}

const char* to_string(VibratorRest r) {
  return r == VibratorRest::flush ? "flush" : "protruding";
}

double estimated_fill_height(const Scene& s) {
  return wedge_fill_height(s.dim, s.N, s.d_mean, s.W, loose_packing(s.dim), s.B, s.alpha);
}

double auto_wall_height(const Scene& s) {
  return estimated_fill_height(s) + 3.0 * s.d_max;
}

double Scene::neighbour_skin() const {
  return skin.value_or((dim == 3 && N >= kSmallSkinFromN ? 0.05 : 0.2) * d_max);
}

double lightest_mass(const Scene& s) {
  return s.rho * std::numbers::pi / 6.0 * s.d_min * s.d_min * s.d_min;
}

namespace {

// Spectral radius of one step of the integrator on a damped linear contact, in units of the
// undamped frequency (h = omega0 dt, zeta the damping ratio). State (x_n, v_{n-1/2}, a_{n-1}):
// the dashpot sees v_{n-1/2} + h/2 a_{n-1}, then the leap-frog kick and drift.
double amplification(double h, double zeta) {
  const Eigen::RowVector3d a(-1.0, -2.0 * zeta, -zeta * h);
  const Eigen::RowVector3d v = Eigen::RowVector3d(0.0, 1.0, 0.0) + h * a;
  const Eigen::RowVector3d x = Eigen::RowVector3d(1.0, 0.0, 0.0) + h * v;
  Eigen::Matrix3d step;
  step << x, v, a;
  return step.eigenvalues().cwiseAbs().maxCoeff();
}

// Largest h = omega0 dt at which no mode of the damped contact grows (bisection; the radius
// grows monotonically past the limit).
double stable_h(double zeta) {
  double lo = 0.0, hi = 2.0;  // 2: the undamped leap-frog limit
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (amplification(mid, zeta) <= 1.0 + 1e-12 ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

double stable_time_step(const Scene& s) {
  // Stiffest modes: two of the lightest particles (reduced mass m/2). The normal contact is
  // damped, and its dashpot sees a predicted velocity (engine/dem/system.hpp), which lowers the
  // limit: about 0.72 / omega0 at the paper's damping against 1.13 / omega0 for a half-step-old
  // velocity. With rotation the undamped tangential spring acts on 3.5 / m_eff (solid spheres).
  const double m_eff = lightest_mass(s) / 2.0;
  const SpringDashpot normal = spring_dashpot(s.k_n, s.c_n, m_eff);
  double dt = stable_h(normal.zeta) / normal.omega0;
  if (const double k_t = s.tangential_stiffness(); k_t > 0.0)
    dt = std::min(dt, 2.0 / std::sqrt(3.5 * k_t / m_eff));
  return dt;
}

void validate(const Scene& s) {
  require(s.dim == 2 || s.dim == 3, "dim", "must be 2 or 3, got " + std::to_string(s.dim));
  require(s.alpha > 0.0 && s.alpha < std::numbers::pi / 2, "alpha_deg",
          "must be in (0, 90) degrees");
  positive(s.B, "B", "D");
  if (s.dim == 3)
    require(std::isfinite(s.W) && s.W >= 1.2 * s.d_max, "W",
            "must be >= 1.2 D: the slab must hold a row of particles, got " +
                format_number(s.W / s.d_max) + " D");
  non_negative(s.wall_height, "wall_height", "D");
  require(s.wall_height == 0.0 || s.wall_height >= 3.0 * s.d_max, "wall_height",
          "must be 0 (follow N) or >= 3 D to leave room for the fill to enter");
  require(s.N >= 1, "N", "must be >= 1, got " + std::to_string(s.N));
  positive(s.d_min, "d_min", "m");
  require(std::isfinite(s.d_max) && s.d_max >= s.d_min, "d_max", "must be >= d_min");
  require(std::isfinite(s.d_mean) && s.d_mean >= s.d_min && s.d_mean <= s.d_max, "d_mean",
          "must lie in [d_min, d_max], got " + format_number(s.d_mean));
  non_negative(s.d_sigma, "d_sigma", "m");
  positive(s.rho, "rho", "kg/m^3");
  positive(s.k_n, "k_n", "N/m");
  non_negative(s.k_na, "k_na", "N/m");
  require(s.k_na < s.k_n, "k_na",
          "must be below k_n (" + format_number(s.k_n) +
              " N/m): the net contact stiffness k_n - k_na must stay positive");
  non_negative(s.cohesion_range, "cohesion_range", "(fraction of the radius)");
  require(s.cohesion_range < 0.5, "cohesion_range", "must be < 0.5 of the radius");
  non_negative(s.c_n, "c_n", "N s/m");
  non_negative(s.tangential_stiffness(), "k_t", "N/m");
  non_negative(s.mu, "mu", "");
  non_negative(s.wall_friction(), "mu_wall", "");
  if (s.vibrators) {
    positive(s.R_vib, "R_vib", "D");
    non_negative(s.A, "A", "D");
    require(s.A <= s.R_vib, "A",
            "must be <= R_vib: the vibrator centre lies R_vib - A outside the wall");
    non_negative(s.f, "f", "Hz");
    non_negative(s.h, "h", "D");
    const double wall = s.wall_height > 0.0 ? s.wall_height : auto_wall_height(s);
    require(s.h + s.R_vib + s.A <= wall, "h",
            "the vibrator top (h + R_vib + A = " + format_number((s.h + s.R_vib + s.A) / s.d_max) +
                " D) must lie below the top of the wall (" + format_number(wall / s.d_max) + " D" +
                (s.wall_height > 0.0 ? "" : ", which follows N; give wall_height to raise it") +
                ")");
  }
  positive(s.dt, "dt", "s");
  positive(s.t_end, "t_end", "s");
  require(s.t_open > 0.0 && s.t_open < s.t_end, "t_open",
          "must be in (0, t_end): the hopper fills before the gate opens");
  require(s.t_vib >= 0.0, "t_vib", "must be >= 0 s");
  require(s.t_end / s.dt <= 1e10, "t_end", "more than 1e10 steps");
  positive(s.g, "g", "m/s^2");
  non_negative(s.fill_speed, "fill_speed", "m/s");
  if (s.skin) positive(*s.skin / s.d_max, "skin", "D");
  require(s.overlap_limit > 0.0 && s.overlap_limit <= 1.0, "overlap_limit", "must be in (0, 1]");
  require(s.stop_fraction > 0.0 && s.stop_fraction <= 1.0, "stop_fraction", "must be in (0, 1]");
  positive(s.remove_below, "remove_below", "D");
  positive(s.curve_interval, "curve_interval", "s");
  positive(s.count_interval, "count_interval", "s");
  positive(s.fill_interval, "fill_interval", "s");
  const double dt_max = stable_time_step(s);
  if (!s.force_dt)
    require(s.dt <= dt_max, "dt",
            "must not exceed the stability estimate " + format_number(dt_max) +
                " s (limit of the integrator on a damped contact between the lightest particles); "
                "set force_dt to run anyway");
}

VibrationMeasures vibration_measures(const Scene& s, double t_stop) {
  VibrationMeasures m;
  if (!(s.f > 0.0 && s.A > 0.0)) return m;
  const double w = 2.0 * std::numbers::pi * s.f;
  m.gamma = s.A * w * w / s.g;
  m.peak_speed = s.A * w;
  m.cycles = s.f * std::max(0.0, t_stop - s.t_vib);
  return m;
}

}  // namespace hopperflow::dem
