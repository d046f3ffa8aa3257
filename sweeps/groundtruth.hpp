// The statistical estimator checked against a DEM ground truth (docs/statistics.md, "Measured
// on a DEM ground truth"): a probability sweep of one cell on a dense grid of frequencies with
// many seeds, each seed's packing shared by every frequency. The dense grid gives the cell's
// values without the model: P0 and P_max as the shares of total runs at 0 Hz and at f_max, f_on
// and f_crit as the crossings of the isotonic (non-decreasing) fit of every run. The adaptive
// search is then run on disjoint blocks of the seeds, answered from the stored runs, and each
// block's intervals are checked against those values.
#pragma once

#include <string>
#include <vector>

#include "sweeps/statistical.hpp"

namespace hopperflow::sweeps {

// A cell's values read off the dense grid.
struct DenseValues {
  double p0 = 0.0, p_max = 0.0;
  bool has_onset = false;  // P_max - P0 >= kEffect: f_on is defined
  double f_on = 0.0;       // Hz, where the isotonic fit is half-way from P0 to P_max
  double f_crit = 0.0;     // kFcritZero, Hz, or kFcritInfinite (where it reaches the level)
  int seeds = 0, frequencies = 0;
};

// One block's search: the result, and whether a value lies in its interval (f_on only where the
// dense grid has an onset).
struct BlockCheck {
  int first_seed = 0;  // the block's seeds: first_seed .. first_seed + block - 1
  StatisticalResult result;
  bool p0 = false, p_max = false, f_on = false, f_crit = false;
  bool out_of_seeds = false;  // the search asked for more seeds at a frequency than the block has
};

struct GroundTruthCoverage {
  std::string name;  // the sweep's
  DenseValues dense;
  std::vector<BlockCheck> blocks;
  int intervals = 0, covered = 0;  // over every block and every defined quantity
};

// db: a finished probability sweep of one cell (B, h fixed) with a frequency axis that starts at
// 0 and is evenly spaced, every seed run at every frequency. The search uses the settings s with
// f_max the top of the grid and its spacing as the step; blocks of `block` consecutive seeds.
// Throws InputError for any other database.
GroundTruthCoverage groundtruth_coverage(const std::string& db, const StatisticalSettings& s,
                                         int block);

}  // namespace hopperflow::sweeps
