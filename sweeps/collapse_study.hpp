// The collapse study of results/REPRODUCTION.md, section 11: probability sweeps at several
// amplitudes (sweeps/collapse-2d-a*.json) read together, cell by cell (B, h), to find which
// vibration variable P(total) and the time to discharge follow (sweeps/collapse.hpp). Reads the
// databases only; `hopperflow study collapse` prints the tables and draws the figures.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sweeps/collapse.hpp"

namespace hopperflow::sweeps {

// A vibrated run of the study, with what its scene says of it.
struct StudyRun {
  Trial trial;
  double gamma = 0.0;              // A (2 pi f)^2 / g
  double speed = 0.0;              // 2 pi A f, m/s
  double cycles = 0.0;             // f (t_end - t_vib): cycles in the vibration window
  std::optional<double> to_total;  // t90 - t_vib, s (total runs)
  double window = 0.0;             // t_end - t_vib, s: where a run that is not total is censored
};

struct StudyCell {
  double B = 0.0, h = 0.0;                   // D
  std::vector<StudyRun> runs;                // f > 0, status ok
  std::map<double, std::pair<int, int>> p0;  // A (m) -> (total, n) of the unvibrated runs
  int left_out = 0;                          // unstable or escaped runs
};

struct CollapseStudy {
  std::vector<std::string> sweeps;  // the databases' sweep names, in the order read
  std::vector<StudyCell> cells;     // by B, then h
  int physics_version = 0;          // of the databases, if they agree (else 0)
  double D = 1e-4;                  // m: lengths in the tables are in D
};

// Reads the databases (read only). Throws InputError if one is not a probability sweep or the
// databases disagree on anything but A and f.
CollapseStudy read_collapse_study(const std::vector<std::string>& dbs);

// The tables (Markdown) and, into `figures` (a folder, made if missing; empty: none), for each
// cell P(total) against Gamma, v and cycles with a line per amplitude and its band, the median
// time to discharge against Gamma and v, and the held-out loss against the exponent.
std::string collapse_markdown(const CollapseStudy& study);
void collapse_figures(const CollapseStudy& study, const std::string& figures);

}  // namespace hopperflow::sweeps
