// Synthetic cells with a known P(total | f), a known dependence between the runs of one packing,
// and no DEM: the oracle of the statistical method's validation (docs/statistics.md, "Measured on
// synthetic cells"). The generators are of other shapes and dependences than the onset model
// fits, so that its intervals are checked on truth they were not built from.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/random.hpp"
#include "sweeps/statistical.hpp"

namespace hopperflow::sweeps {

enum class Generator {
  logistic,       // P = 1 / (1 + exp(-(f - f_c) / s)) from f = 0, runs mixed per run with a
                  // packing's latent threshold (probability 0.5): the old model
  plateau,        // P0, a logistic rise of width 1-15 Hz to a plateau in (0, 1); independent runs
  jump,           // a step at f_on (0.2 Hz wide) to a plateau; each packing flows exactly above
                  // its own threshold (comonotone)
  wavy,           // a plateau curve; each packing's own P wavers about it (a sine of random phase,
                  // period f_max / 3): outcomes not monotone in f within a packing
  random_effect,  // a plateau curve on the logit scale shifted per packing by N(0, 1.5^2): the
                  // truth is the marginal curve, which is not of the model's shape
  no_effect       // P0 = P_max: vibration does nothing
};
const char* to_string(Generator g);
inline constexpr Generator kGenerators[] = {Generator::logistic,      Generator::plateau,
                                            Generator::jump,          Generator::wavy,
                                            Generator::random_effect, Generator::no_effect};

// A cell drawn from a generator: its runs, and its true quantities by the definitions of SPEC
// section 4 on its marginal curve P(f): P0 = P(0), P_max = P(f_max), f_on where P first reaches
// (P0 + P_max) / 2, f_crit where it first reaches the level (kFcritZero, kFcritInfinite).
class SyntheticCell {
 public:
  SyntheticCell(Generator g, dem::Random& rng, double f_max, double level);
  // The outcome of replicate r at f; the packing's latent values are drawn at its first run.
  bool total(double f, int replicate, dem::Random& rng);
  double p(double f) const;  // the marginal P(total | f)
  double p0() const { return p(0.0); }
  double p_max() const { return p(f_max_); }
  bool has_onset() const { return p_max() - p0() >= kEffect; }
  double f_on() const;
  double f_crit() const;

 private:
  double curve(double f) const;  // the generator's curve before the packing's effect
  double crossing(double target) const;
  Generator g_;
  double f_max_, level_;
  double p0_ = 0.0, p_max_ = 0.0, f_on_ = 0.0, w_ = 1.0;
  struct Packing {
    double u = 0.0, phase = 0.0, shift = 0.0;
  };
  std::vector<Packing> packings_;
};

// The adaptive search on a synthetic cell.
StatisticalResult run_adaptive(SyntheticCell& cell, const StatisticalSettings& s, double f_max,
                               double step, dem::Random& rng);

// Coverage of one reported quantity over cells: how often the interval held the truth, and the
// bias of the median with its standard error. The coverage counts the cells whose truth lies
// inside the quantity's range; a truth at a bound (a probability within kBoundBand of 0 or 1, an
// f_crit of 0 or infinity) is counted apart, since an interval that reaches the bound, as an
// exact binomial one does, covers it by construction. The bias counts the cells whose value the
// tool states as a number (f_on where the effect is decided and probed, f_crit where its class
// is decided finite; P0 and P_max always).
inline constexpr double kBoundBand = 0.05;
struct QuantityCoverage {
  int cells = 0, covered = 0;  // truth inside the range
  int at_bound = 0, at_bound_covered = 0;
  int stated = 0;  // cells in the bias
  double bias = 0.0, bias_se = 0.0;
  double coverage() const { return cells > 0 ? static_cast<double>(covered) / cells : 0.0; }
};

struct CoverageStudy {
  Generator generator = Generator::plateau;
  int cells = 0;
  QuantityCoverage p0, p_max, f_on, f_crit;
  int stated = 0, wrong = 0;  // cells whose f_crit class was stated; of them, wrong
  double median_runs = 0.0;
  double mean_rho = 0.0;
};
CoverageStudy coverage_study(Generator g, int cells, const StatisticalSettings& s, double f_max,
                             double step, std::uint64_t seed);

}  // namespace hopperflow::sweeps
