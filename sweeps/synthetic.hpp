// Synthetic cells with a known logistic P(total | f) and no DEM: the oracle of the statistical
// method's tests and of `hopperflow bench fcrit` (coverage of the interval, bias of the
// estimate, runs the adaptive search needs against a plain grid of frequencies x replicates).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/random.hpp"
#include "sweeps/statistical.hpp"

namespace hopperflow::sweeps {

struct SyntheticCell {
  double f_c = 75.0;  // Hz: P(total | f_c) = 0.5
  double s = 5.0;     // Hz: P = 1 / (1 + exp(-(f - f_c) / s))
  // How the runs of one replicate (one packing) relate: 0 = independent draws at every f;
  // 1 = each replicate has a latent threshold u and is total exactly where P(f) > u (it flows
  // above its own critical frequency: the strongest common-random-numbers correlation).
  double packing_effect = 0.0;
  double p(double f) const;
  double fcrit(double level) const;  // Hz
};

// f_c uniform in [0.13, 0.87] f_max, s log-uniform over the prior's range [f_max/300, f_max/2]
// (a Bayesian interval has its nominal coverage on average over truths drawn from its prior).
SyntheticCell draw_cell(dem::Random& rng, double f_max, double packing_effect);

// The adaptive search on a synthetic cell.
StatisticalResult run_adaptive(const SyntheticCell& cell, const StatisticalSettings& s,
                               double f_max, double step, dem::Random& rng);

// A plain design: `replicates` seeds at every multiple of `spacing` in [0, f_max] (and f_max).
StatisticalResult run_grid(const SyntheticCell& cell, const StatisticalSettings& s, double f_max,
                           double spacing, int replicates, dem::Random& rng);

struct CoverageStudy {
  int cells = 0;
  double coverage = 0.0;     // share of cells whose interval holds the true f_crit
  double bias = 0.0;         // mean of estimate - truth, Hz
  double bias_se = 0.0;      // its standard error, Hz
  double sd = 0.0;           // of the error, Hz
  double median_runs = 0.0;  // per cell
  double mean_design_effect = 0.0;
};
CoverageStudy coverage_study(int cells, double packing_effect, const StatisticalSettings& s,
                             double f_max, double step, std::uint64_t seed);

struct DesignRow {
  std::string design;          // "adaptive" or "grid 10 Hz x 4"
  double runs_per_cell = 0.0;  // median
  double mean_runs = 0.0;      // mean (cells that spend the whole budget weigh in)
  double reached = 0.0;        // share of cells whose interval (within [0, f_max]) is <= ci_width
  double coverage = 0.0;
  double median_width = 0.0;  // Hz, within [0, f_max]
};
// The adaptive search (ci_width of s, a budget of 16 rounds) against grids of spacing f_max/15,
// f_max/7.5, f_max/5 with 2, 4, 8 and 16 replicates, on the same synthetic cells.
std::vector<DesignRow> compare_designs(int cells, double packing_effect,
                                       const StatisticalSettings& s, double f_max, double step,
                                       std::uint64_t seed);

}  // namespace hopperflow::sweeps
