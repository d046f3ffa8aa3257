#include "sweeps/bisection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hopperflow::sweeps {

const char* to_string(FlowClass c) {
  switch (c) {
    case FlowClass::none:
      return "none";
    case FlowClass::partial:
      return "partial";
    case FlowClass::total:
      return "total";
  }
  return "?";
}

FlowClass flow_class_from(const std::string& text) {
  for (const FlowClass c : {FlowClass::none, FlowClass::partial, FlowClass::total})
    if (text == to_string(c)) return c;
  throw std::invalid_argument("unknown flow class '" + text + "'");
}

FlowClass classify(double fraction, const Thresholds& t) {
  if (fraction >= t.total) return FlowClass::total;
  if (fraction < t.none) return FlowClass::none;
  return FlowClass::partial;
}

namespace {
std::string hz(double f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", f);
  return buf;
}
}  // namespace

std::string FcritResult::text(double f_max) const {
  std::string out;
  switch (kind) {
    case zero:
      out.append("0");
      break;
    case infinite:
      out.append("\u221e(").append(hz(f_max)).append(")");
      break;
    case bracket:
      out.append(hz(lo)).append("\u2013").append(hz(hi));
      break;
  }
  if (slow_f) out.append(", c").append(hz(*slow_f));
  if (partial_low) out.append(" (partial at ").append(hz(lo)).append(")");
  if (non_monotonic) out.append(" (non-monotonic)");
  if (unstable) out.append(" (unstable)");
  return out;
}

int max_probes(const FcritSettings& s) {
  int n = 2;  // f = 0 and f_max, then two bisections (to the total run, then to the none below)
  for (double width = s.f_max; width > s.tolerance; width /= 2) n += 2;
  return n + (s.check_above ? 1 : 0);
}

const Probe* BisectionSearch::find(double f) const {
  for (const Probe& p : probes_)
    if (p.f == f) return &p;
  return nullptr;
}

// Bisects (lo, hi) on the tolerance grid: a probe for which `upper` holds moves hi down,
// any other moves lo up. Returns the frequency to probe next, if the bracket is not yet narrow.
std::optional<double> BisectionSearch::narrow(double& lo, double& hi,
                                              bool (*upper)(FlowClass)) const {
  while (hi - lo > s_.tolerance * (1.0 + 1e-9)) {
    double mid = std::round(0.5 * (lo + hi) / s_.tolerance) * s_.tolerance;
    if (mid <= lo || mid >= hi) mid = 0.5 * (lo + hi);  // off the grid only if it must be
    if (mid <= lo || mid >= hi) break;                  // no double left between them
    const Probe* p = find(mid);
    if (!p) return mid;
    (upper(p->flow) ? hi : lo) = mid;
  }
  return std::nullopt;
}

BisectionSearch::State BisectionSearch::replay() const {
  State st;
  auto ask = [&](double f) {
    st.next = f;
    return st;
  };
  auto end = [&](FcritResult::Kind kind) {
    st.kind = kind;
    return st;
  };
  const Probe* p0 = find(0.0);
  if (!p0) return ask(0.0);
  if (p0->flow == FlowClass::total) return end(FcritResult::zero);
  const Probe* top = find(s_.f_max);
  if (!top) return ask(s_.f_max);
  if (top->flow != FlowClass::total) return end(FcritResult::infinite);
  // First the lowest total: between the last run that was not total and the first that was.
  double below = 0.0, hi = s_.f_max;
  if (const auto f = narrow(below, hi, [](FlowClass c) { return c == FlowClass::total; }))
    return ask(*f);
  // The bracket's lower end is a run with no significant discharge (paper, Table 4: "lowest
  // value had no significant discharge"). Where the run below the total one was partial, bisect
  // again between the highest such run below it and the nearest run that discharged something.
  // Without a run of class none below (the unvibrated one partial), lo stays at 0.
  double lo = find(below)->flow == FlowClass::none ? below : 0.0;
  if (lo != below && p0->flow == FlowClass::none) {
    double some = below;
    if (const auto f = narrow(lo, some, [](FlowClass c) { return c != FlowClass::none; }))
      return ask(*f);
  }
  st.kind = FcritResult::bracket;
  st.lo = lo;
  st.hi = hi;
  st.partial_low = find(lo)->flow != FlowClass::none;
  if (s_.check_above && hi + s_.tolerance < s_.f_max && !find(hi + s_.tolerance))
    st.next = hi + s_.tolerance;
  return st;
}

FcritResult find_fcrit(const FcritSettings& s, double t_vib,
                       const std::function<Probe(double)>& probe) {
  BisectionSearch search(s, t_vib);
  while (const std::optional<double> f = search.next()) search.add(probe(*f));
  return search.result();
}

FcritResult BisectionSearch::result() const {
  const FcritSettings& s = s_;
  const State st = replay();
  FcritResult r;
  r.kind = st.kind;
  r.lo = st.lo;
  r.hi = st.hi;
  r.partial_low = st.partial_low;
  r.probes = probes_;
  for (const Probe& p : r.probes) r.unstable = r.unstable || p.unstable;
  // Monotonicity: nothing below hi may be total, nothing at or above hi may fail. The probe
  // above the bracket can break this, and so can a total run met by the bisection below it.
  const double hi =
      r.kind == FcritResult::zero ? 0.0 : (r.kind == FcritResult::infinite ? 1e300 : r.hi);
  for (const Probe& p : r.probes) {
    if (p.f < hi && p.flow == FlowClass::total) r.non_monotonic = true;
    if (p.f >= hi && p.flow != FlowClass::total) r.non_monotonic = true;
  }
  // "c": a total discharge much slower than the fastest total probe of the cell (Table 4).
  double fastest = 1e300;
  for (const Probe& p : r.probes)
    if (p.flow == FlowClass::total && p.t90 && p.f > 0.0)
      fastest = std::min(fastest, *p.t90 - t_vib_);
  for (const Probe& p : r.probes)
    if (p.flow == FlowClass::total && p.t90 && p.f > 0.0 &&
        *p.t90 - t_vib_ > s.slow_factor * std::max(fastest, 1e-9) && (!r.slow_f || p.f < *r.slow_f))
      r.slow_f = p.f;
  return r;
}

}  // namespace hopperflow::sweeps
