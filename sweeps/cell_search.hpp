// One cell's search for runs, whatever the sweep's mode: grid and probability (one round: the
// cell's replicates at its own frequency), bisection (one probe a round), statistical (rounds of
// replicates, statistical.hpp). It also keeps the fastest discharges of the cell's runs round by
// round, the bound a run of the next round may stop early by (dem/early_stop.hpp): a bound from
// earlier rounds only, so that the runs are the same whatever order a round's runs finish in.
// The scheduler drives it with simulated runs, the early-stop replay with stored ones.
#pragma once

#include <optional>
#include <variant>
#include <vector>

#include "dem/early_stop.hpp"
#include "sweeps/bisection.hpp"
#include "sweeps/statistical.hpp"
#include "sweeps/store.hpp"
#include "sweeps/sweep_spec.hpp"

namespace hopperflow::sweeps {

class CellSearch {
 public:
  CellSearch(const SweepSpec& spec, const Cell& cell);

  // The runs of the next round; empty once the search is over. Call again only after every run
  // of the round has been added.
  std::vector<RunRequest> next();

  // A run's answer; its curve (points with .t and .fraction) feeds the fastest discharges unless
  // the run ended unstable or escaped.
  template <class Curve>
  void add(const RunRequest& r, double fraction, std::optional<double> t90, bool unstable,
           const Curve& curve) {
    if (!unstable) fastest_.add(curve);
    answer(r, fraction, t90, unstable);
  }

  // The fastest discharges of the rounds before the current one.
  const dem::FastestDischarge& earlier() const { return earlier_; }

  // The early stop of a run of the current round at `margin`: the bound of the earlier rounds;
  // a bisection's runs must keep their none/partial label too (it bisects on it).
  dem::EarlyStop early_stop(double margin) const {
    const bool three_classes = std::holds_alternative<BisectionSearch>(search_);
    return {earlier_, margin, spec_.thresholds.total, three_classes ? spec_.thresholds.none : 0.0};
  }

  // Writes the cell's result into the store, marking it settled; returns the runs it requested.
  int settle(Store& store) const;

 private:
  struct Grid {
    double f = 0.0;
    int replicates = 1;
    bool asked = false;
  };
  using Search = std::variant<Grid, BisectionSearch, StatisticalSearch>;
  static Search search_of(const SweepSpec& spec, const Cell& cell);
  void answer(const RunRequest& r, double fraction, std::optional<double> t90, bool unstable);

  const SweepSpec& spec_;
  const Cell& cell_;
  Search search_;
  dem::FastestDischarge fastest_, earlier_;
};

// The runs a cell of this sweep may ask for: an upper bound (for progress estimates).
int runs_per_cell(const SweepSpec& spec);

}  // namespace hopperflow::sweeps
