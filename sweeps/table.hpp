// Table 4-style matrices rebuilt from a sweep database alone: rows and columns from the stored
// definition (B and h by default), the DEM's f_crit in the paper's notation (or the discharged
// fraction in grid mode), the stress-arc prediction for each cell, and the paper's value.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sweeps/collapse.hpp"
#include "sweeps/store.hpp"
#include "sweeps/sweep_spec.hpp"

namespace hopperflow::sweeps {

// The stress-arc model's verdict on a cell (docs/continuum.md, "Scaling to the DEM hopper").
enum class ArcPrediction {
  none,              // no prediction (the model's inputs are out of its range)
  flows_unvibrated,  // "0"
  flows_vibrated,    // "flow": vibration at h lets it flow
  arches,            // "arch"
  not_applicable,    // "n/a": phi_w > phi, outside the model
};
const char* to_string(ArcPrediction p);  // "", "0", "flow", "arch", "n/a"

struct Matrix {
  std::string group;  // the values of the axes other than rows and columns
  std::vector<std::string> rows, columns;
  std::vector<std::vector<std::string>> dem;  // [row][column]; "" where no cell, "..." pending
  std::vector<std::vector<ArcPrediction>> arc;
  std::vector<std::vector<std::string>> paper;  // "" where the paper has no value
  // The cell's frequency as Gamma, v and cycles in the window (at f_crit in fcrit mode)
  std::vector<std::vector<std::string>> vibration;
  // probability: the Kaplan-Meier median time from t_vib to the first break (10 % discharged)
  // with its interval, and how many runs broke; statistical: the same at f_max, and at every
  // probed frequency (first_break_by_f)
  std::vector<std::vector<std::string>> first_break, first_break_by_f;
  // statistical: P0, the onset and the plateau (StatisticalResult::onset_text)
  std::vector<std::vector<std::string>> onset;
  std::vector<std::vector<CellKind>> kind;      // CellKind::none where no cell
  std::vector<std::vector<StoredCell>> stored;  // the cell's record (statistical numbers)
  std::vector<std::vector<int>> cell_id;        // the cell's index in the sweep; -1 where none
  std::vector<std::vector<double>> mean_p;      // probability: k / n; NaN otherwise
  std::vector<std::vector<BinomialEstimate>> p_total;  // probability: P(total) and its interval
};

// A bisection sweep over a seed axis: per cell of the rows and columns, the distribution of the
// packings' bisections and where the paper's value lies in it (sweeps/protocol.hpp).
struct ProtocolMatrix {
  std::vector<std::string> rows, columns;
  std::vector<std::vector<std::string>> ours, paper, comparison;  // "" where none
  int packings = 0;                                               // seeds of the axis
};

struct Tables {
  std::string name;
  std::string row_axis, column_axis;
  std::string arc_note;      // how the stress-arc column was made
  bool grid = false;         // grid mode: cells hold discharged fractions, not f_crit
  bool statistical = false;  // fcrit mode, statistical method: estimate [interval]
  bool probability = false;  // probability mode: P(total) [interval], k/n
  ProbabilitySettings probability_settings;
  StatisticalSettings settings;
  double f_max = 0.0;            // Hz
  int compared = 0, agreed = 0;  // protocol: paper cells compared, and agreeing
  std::vector<Matrix> matrices;
  std::optional<ProtocolMatrix> protocol;
};

Tables build_tables(const Store& store);

// Survival in time (SPEC section 4): a run's time from t_vib to its arch's first break (t10, 10 %
// discharged; 0 if before t_vib), or, right-censored, to its end when it never broke: its curve's
// last point (t_end or an early stop), else t_vib + cycles / f (t_end unvibrated). A stop is not
// independent of the run (it ends runs that flow slowly), so curves of sweeps run with the early
// stop are read from fewer runs in the window's last hundredths of a second.
std::pair<double, bool> first_break(const StoredRun& r, const dem::Scene& s);
// A cell's Kaplan-Meier curves of those times, one per frequency (runs that ended ok), so that
// P(first break within T of vibration) = 1 - S(T) can be read for any T up to the runs' end.
std::map<double, SurvivalCurve> first_break_curves(const std::vector<StoredRun>& runs,
                                                   const dem::Scene& s, double confidence);

enum class TableFormat { md, csv, tex };
std::string render(const Tables& t, TableFormat format);

// A heat map per matrix; with several matrices, the files are PATH with -1, -2 ... before .png.
// Statistical sweeps colour the cells by the plateau P_max.
void write_heatmaps(const Tables& t, const std::string& path);

// Statistical sweeps: one PNG per settled cell in `dir` (created if missing), P(total | f) with
// its band and every run as a point (total at 1, otherwise at 0, spread a little by seed) and the
// observed fraction per frequency. Probability sweeps: one PNG per matrix, P(total) against the
// row axis, a line per column value with its interval dashed. Returns the number of pictures.
// Statistical cells also get NAME-first-break.png: P(first break within T of vibration) per
// probed frequency (first_break_curves) with its band.
int write_curves(const Store& store, const Tables& t, const std::string& dir);

// The first-break curves of one cell as a PNG: 1 - S(T) per frequency from T = 0 to t_last (s).
void write_first_break_plot(const std::map<double, SurvivalCurve>& curves, double t_last,
                            double confidence, const std::string& title, const std::string& file);

}  // namespace hopperflow::sweeps
