// Where the arch stands when vibration starts (results/REPRODUCTION.md, section 13): the cells of
// probability sweeps run to t_vib, replicate by replicate, and the blocked bed read off its
// contacts (dem/arch.hpp). The state at t_vib does not depend on f, so cells that differ only in
// f are one cell here. `hopperflow study arch` prints the table.
#pragma once

#include <string>
#include <vector>

#include "dem/arch.hpp"

namespace hopperflow::sweeps {

struct ArchCell {
  std::string sweep;                 // its sweep's name
  std::string label;                 // the cell's parameters but f, "B=12 h=0"
  double D = 1e-4;                   // m, the length unit of the table
  std::vector<std::uint64_t> seeds;  // one a replicate
  std::vector<dem::ArchState> states;
  std::vector<bool> blocked;  // the replicate's bed held (less than 5 % discharged by t_vib)
  // With a frequency: the same replicates vibrated at it to t_end, the bed read again over the
  // last cycle (the supports averaged over 8 phases, the gap at its smallest: the vibrator at
  // full stroke; the rest at t_end), and its discharged fraction (an arch that held, or
  // re-formed, leaves it below 0.9).
  std::vector<dem::ArchState> after;
  std::vector<double> fraction;
};

// Runs every cell's replicates to t_vib on `threads` threads (the same numbers at any count),
// and with f > 0 (Hz) on to t_end vibrated at f. Throws InputError for a sweep that is not of
// mode probability.
std::vector<ArchCell> run_arch_study(const std::vector<std::string>& sweep_files, int threads,
                                     int strong, double f = 0.0);

// A row a cell: the means over the blocked replicates with their standard errors; with a
// frequency, a second table of the beds that held to t_end.
std::string arch_markdown(const std::vector<ArchCell>& cells, int strong, double f = 0.0);

}  // namespace hopperflow::sweeps
