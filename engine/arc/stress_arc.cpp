#include "arc/stress_arc.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "common/format.hpp"

namespace hopperflow::arc {
namespace {

// (1 - r^a) / a for r = exp(L), with its limit -L at a = 0; expm1 keeps it accurate near 0.
double one_minus_power_over(double a, double L) {
  if (std::abs(a * L) < 1e-12) return -L;
  return -std::expm1(a * L) / a;
}

double deg(double rad) {
  return rad * 180.0 / std::numbers::pi;
}

}  // namespace

const char* to_string(StressState state) {
  return state == StressState::passive ? "passive" : "active";
}

void validate(const Material& m) {
  if (!(m.phi > 0.0 && m.phi < std::numbers::pi / 2))
    throw InvalidInput("phi", "must be in (0, 90) degrees, got " + format_number(deg(m.phi)));
  if (!(m.phi_w >= 0.0))
    throw InvalidInput("phi_w", "must be >= 0 degrees, got " + format_number(deg(m.phi_w)));
  if (m.phi_w > m.phi * (1.0 + 1e-12))
    throw InvalidInput("phi_w", "must not exceed phi (" + format_number(deg(m.phi)) +
                                    " degrees): a wall rougher than the material shears inside "
                                    "the material, got " +
                                    format_number(deg(m.phi_w)));
  if (!(m.T >= 0.0) || !std::isfinite(m.T))
    throw InvalidInput("T", "must be a finite stress >= 0 Pa, got " + format_number(m.T));
  if (!(m.rho_b > 0.0) || !std::isfinite(m.rho_b))
    throw InvalidInput("rho_b",
                       "must be a finite density > 0 kg/m^3, got " + format_number(m.rho_b));
  if (!(m.g > 0.0) || !std::isfinite(m.g))
    throw InvalidInput("g", "must be > 0 m/s^2, got " + format_number(m.g));
}

void validate(const Hopper& h) {
  validate(h.material);
  const Wedge& w = h.wedge;
  if (!(w.alpha > 0.0 && w.alpha < std::numbers::pi / 2))
    throw InvalidInput("alpha", "must be in (0, 90) degrees, got " + format_number(deg(w.alpha)));
  if (!(w.H > 0.0) || !std::isfinite(w.H))
    throw InvalidInput("H", "must be a finite height > 0 m, got " + format_number(w.H));
  if (!std::isfinite(w.S_top)) throw InvalidInput("S_top", "must be finite");
  for (std::size_t i = 0; i < h.vibrated.size(); ++i) {
    const VibratedSection& s = h.vibrated[i];
    const std::string field = "vibrated[" + std::to_string(i) + "]";
    if (!(s.x_bottom >= 0.0 && s.x_top > s.x_bottom))
      throw InvalidInput(field, "needs 0 <= from < to, got from " + format_number(s.x_bottom) +
                                    " to " + format_number(s.x_top));
    if (s.x_top > w.H * (1.0 + 1e-12))
      throw InvalidInput(field, "must lie inside the hopper (to <= H = " + format_number(w.H) +
                                    "), got to " + format_number(s.x_top));
    for (std::size_t j = 0; j < i; ++j) {
      const VibratedSection& o = h.vibrated[j];
      if (s.x_bottom < o.x_top && o.x_bottom < s.x_top)
        throw InvalidInput(field, "must not overlap vibrated[" + std::to_string(j) + "]");
    }
  }
}

// eq 1
double beta(StressState state, double phi, double phi_w) {
  const double ratio = std::min(1.0, std::sin(phi_w) / std::sin(phi));  // = 1 at phi_w = phi
  const double arc = std::asin(ratio);
  return state == StressState::passive ? 0.5 * (arc + phi_w) : 0.5 * (arc - phi_w);
}

// eq 10
double J(StressState state, double phi) {
  const double s = std::sin(phi);
  return state == StressState::passive ? (1.0 + s) / (1.0 - s) : (1.0 - s) / (1.0 + s);
}

// eq 2
double a1(double alpha, double beta) {
  return std::tan(alpha) / std::sin(alpha + beta);
}

// eq 3
double a2(double alpha, double beta) {
  return 1.0 - a1(alpha, beta) * std::cos(alpha + beta);
}

// eq 5: dV/dx = R (a1 (alpha + beta) + a2 sin(alpha + beta))
double element_volume_factor(double alpha, double beta) {
  return a1(alpha, beta) * (alpha + beta) + a2(alpha, beta) * std::sin(alpha + beta);
}

// eq 12
Coefficients coefficients(StressState state, const Material& m, double alpha) {
  Coefficients c;
  c.beta = beta(state, m.phi, m.phi_w);
  c.J = J(state, m.phi);
  c.a1 = a1(alpha, c.beta);
  c.a2 = a2(alpha, c.beta);
  const double wall = std::cos(c.beta) / (c.a1 * std::cos(alpha));
  c.A1 = c.J * wall - 1.0;
  c.A2 = wall * (c.J - 1.0) * m.T;
  c.A3 = m.rho_b * m.g * element_volume_factor(alpha, c.beta) / std::sin(alpha + c.beta);
  return c;
}

// eq 12, written with r = x / x_top:
//   S = A3 x (1 - r^(A1-1)) / (A1-1) - A2 (1 - r^A1) / A1 + S_top r^A1
double closed_form_S(const Coefficients& c, double x, double x_top, double S_top) {
  const double L = std::log(x / x_top);
  return c.A3 * x * one_minus_power_over(c.A1 - 1.0, L) - c.A2 * one_minus_power_over(c.A1, L) +
         S_top * std::exp(c.A1 * L);
}

// eq 8 with E = J S + (J - 1) T (eq 9) and R = a1 x: x dS/dx = A1 S + A2 - A3 x.
double dS_dx(const Coefficients& c, double x, double S) {
  return (c.A1 * S + c.A2) / x - c.A3;
}

std::vector<Section> sections(const Hopper& h) {
  std::vector<VibratedSection> vib = h.vibrated;
  std::sort(vib.begin(), vib.end(),
            [](const VibratedSection& a, const VibratedSection& b) { return a.x_top > b.x_top; });
  std::vector<Section> out;
  double x = h.wedge.H;
  for (const VibratedSection& v : vib) {
    const double top = std::min(v.x_top, h.wedge.H);
    if (top < x) out.push_back({x, top, StressState::passive});
    out.push_back({top, v.x_bottom, StressState::active});
    x = v.x_bottom;
  }
  if (x > 0.0) out.push_back({x, 0.0, StressState::passive});
  return out;
}

namespace {

// Walks the stack from the top, calling visit(section, coefficients, S at its top) for each
// section until visit returns true.
template <class Visit>
void walk(const Hopper& h, Visit&& visit) {
  const Coefficients passive = coefficients(StressState::passive, h.material, h.wedge.alpha);
  const Coefficients active = coefficients(StressState::active, h.material, h.wedge.alpha);
  double S = h.wedge.S_top;
  for (const Section& s : sections(h)) {
    const Coefficients& c = s.state == StressState::passive ? passive : active;
    if (visit(s, c, S)) return;
    if (s.x_bottom > 0.0) S = closed_form_S(c, s.x_bottom, s.x_top, S);
  }
}

}  // namespace

double stress_at(const Hopper& h, double x) {
  validate(h);
  if (!(x > 0.0 && x <= h.wedge.H * (1.0 + 1e-12)))
    throw InvalidInput("x", "must be in (0, H], got " + format_number(x));
  double result = 0.0;
  walk(h, [&](const Section& s, const Coefficients& c, double S_top) {
    if (x < s.x_bottom) return false;
    result = closed_form_S(c, x, s.x_top, S_top);
    return true;
  });
  return result;
}

std::vector<ProfilePoint> profile(const Hopper& h, int points, double x_min) {
  validate(h);
  if (points < 2) throw InvalidInput("points", "must be >= 2");
  if (!(x_min > 0.0 && x_min < h.wedge.H)) throw InvalidInput("x_min", "must be in (0, H)");
  std::vector<ProfilePoint> out;
  out.reserve(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    const double x = h.wedge.H + (x_min - h.wedge.H) * i / (points - 1);
    out.push_back({x, stress_at(h, x)});
  }
  return out;
}

double critical_x(const Hopper& h, double tolerance) {
  validate(h);
  const double H = h.wedge.H;
  if (h.wedge.S_top < 0.0) return H;
  double found = 0.0;
  walk(h, [&](const Section& s, const Coefficients& c, double S_top) {
    auto S = [&](double x) { return closed_form_S(c, x, s.x_top, S_top); };
    // Sample the section densely; the bottom section goes geometrically down towards the apex.
    std::vector<double> xs;
    const int n = 4000;
    const double bottom = s.x_bottom > 0.0 ? s.x_bottom : s.x_top / n;
    for (int i = 1; i <= n; ++i) xs.push_back(s.x_top + (bottom - s.x_top) * i / n);
    if (s.x_bottom <= 0.0)
      for (double x = bottom * 0.9; x > 1e-9 * H; x *= 0.9) xs.push_back(x);
    double hi = s.x_top;  // S(hi) >= 0
    for (double x : xs) {
      if (S(x) < 0.0) {
        double lo = x;  // S(lo) < 0
        while (hi - lo > tolerance) {
          const double mid = 0.5 * (lo + hi);
          (S(mid) < 0.0 ? lo : hi) = mid;
          if (mid == lo && mid == hi) break;
        }
        found = 0.5 * (lo + hi);
        return true;
      }
      hi = x;
    }
    return false;
  });
  return found;
}

double critical_outlet(const Hopper& h) {
  return 2.0 * critical_x(h) * std::tan(h.wedge.alpha);
}

double calibrate_T(Hopper h, double x_target) {
  validate(h);
  if (!(x_target > 0.0 && x_target < h.wedge.H))
    throw InvalidInput("x_target", "the calibration arch must lie inside the hopper (0, H = " +
                                       format_number(h.wedge.H) + "), got " +
                                       format_number(x_target));
  h.vibrated.clear();
  auto xc = [&](double T) {
    h.material.T = T;
    return critical_x(h);
  };
  // A larger cohesion raises the critical arch (monotone in T): bisect on log T.
  double lo = 1e-9, hi = 1e12;
  if (xc(lo) > x_target || xc(hi) < x_target)
    throw InvalidInput("x_target", "no cohesive stress T in [1e-9, 1e12] Pa puts the arch at " +
                                       format_number(x_target) + " m");
  for (int i = 0; i < 200 && hi / lo > 1.0 + 1e-14; ++i) {
    const double mid = std::sqrt(lo * hi);
    (xc(mid) < x_target ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

}  // namespace hopperflow::arc
