// The search for the critical frequency of a cell (SPEC section 4, paper Table 4): probe f = 0; if
// the discharge is total, f_crit = 0. Probe f_max; if it is not total, f_crit = infinity(f_max).
// Otherwise bisect between the last "not total" and the first "total" probe, on a grid of the
// tolerance, until the bracket is no wider than the tolerance; if the probe below it discharged
// partly, bisect below it to the highest run with no significant discharge (class none), the
// bracket's lower end. A probe just above the bracket checks monotonicity. Pure logic over a
// probe function, so it is tested on fake models.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hopperflow::sweeps {

enum class FlowClass { none, partial, total };
const char* to_string(FlowClass c);
FlowClass flow_class_from(const std::string& text);  // throws std::invalid_argument

struct Thresholds {
  double none = 0.10;   // below: no significant discharge
  double total = 0.90;  // at least: total discharge
};
FlowClass classify(double discharged_fraction, const Thresholds& t);

struct Probe {
  double f = 0.0;             // Hz
  double fraction = 0.0;      // discharged fraction at the end
  std::optional<double> t90;  // s
  FlowClass flow = FlowClass::none;
  bool unstable = false;  // the run stopped as unstable: its fraction is not a result
};

struct FcritSettings {
  double f_max = 150.0;      // Hz
  double tolerance = 5.0;    // Hz: final bracket width and probe grid
  bool check_above = true;   // probe one tolerance above the bracket to test monotonicity
  double slow_factor = 1.5;  // a total probe slower than this times the fastest is "c" (circa)
};

struct FcritResult {
  enum Kind { zero, bracket, infinite } kind = zero;
  double lo = 0.0, hi = 0.0;             // Hz: class none at lo, total at hi (kind == bracket)
  bool partial_low = false;              // no run was of class none: lo = 0 discharged partly
  std::optional<double> slow_f;          // lowest total probe discharging "significantly slower"
  bool non_monotonic = false;            // a run at or above hi not total, or one below it total
  bool unstable = false;                 // some probe of the cell ended unstable
  std::vector<Probe> probes;             // in the order they were made
  std::string text(double f_max) const;  // the paper's notation: 0, 60-70, 60-70 c65, inf(150)
};

// The bisection as a state machine fed one probe at a time: next() is the frequency to probe
// (none once the search is over), add() its answer. A scheduler runs many at once.
// t_vib (s) is the scene's: the "c" flag compares discharge times counted from it.
class BisectionSearch {
 public:
  BisectionSearch(const FcritSettings& s, double t_vib) : s_(s), t_vib_(t_vib) {}
  std::optional<double> next() const { return replay().next; }
  void add(const Probe& p) { probes_.push_back(p); }
  FcritResult result() const;

 private:
  struct State {
    std::optional<double> next;
    FcritResult::Kind kind = FcritResult::zero;
    double lo = 0.0, hi = 0.0;
    bool partial_low = false;
  };
  State replay() const;  // the search's path through the probes made so far
  std::optional<double> narrow(double& lo, double& hi, bool (*upper)(FlowClass)) const;
  const Probe* find(double f) const;
  FcritSettings s_;
  double t_vib_ = 0.0;         // s
  std::vector<Probe> probes_;  // in the order they were made
};

// probe(f) runs (or looks up) the cell at frequency f; the cell's vibration starts at t_vib (s).
FcritResult find_fcrit(const FcritSettings& s, double t_vib,
                       const std::function<Probe(double)>& probe);

// An upper bound of the probes a cell needs (for progress estimates): f = 0, f_max, both
// bisections to the tolerance and the probe above the bracket.
int max_probes(const FcritSettings& s);

}  // namespace hopperflow::sweeps
