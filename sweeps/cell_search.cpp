#include "sweeps/cell_search.hpp"

namespace hopperflow::sweeps {

int runs_per_cell(const SweepSpec& spec) {
  if (spec.mode == Mode::grid) return 1;
  if (spec.mode == Mode::probability) return spec.probability.replicates;
  return spec.method == FcritMethod::bisection ? max_probes(spec.fcrit)
                                               : max_runs_of(spec.statistical);
}

CellSearch::Search CellSearch::search_of(const SweepSpec& spec, const Cell& cell) {
  if (spec.mode != Mode::fcrit) return Grid{cell.scene.f, runs_per_cell(spec), false};
  if (spec.method == FcritMethod::bisection) return BisectionSearch(spec.fcrit, cell.scene.t_vib);
  return StatisticalSearch(spec.statistical, spec.fcrit.f_max, spec.fcrit.tolerance,
                           spec.fcrit.slow_factor);
}

CellSearch::CellSearch(const SweepSpec& spec, const Cell& cell)
    : spec_(spec), cell_(cell), search_(search_of(spec, cell)) {}

std::vector<RunRequest> CellSearch::next() {
  earlier_ = fastest_;
  std::vector<RunRequest> requests;
  if (auto* g = std::get_if<Grid>(&search_)) {
    if (!g->asked)
      for (int r = 0; r < g->replicates; ++r) requests.push_back({g->f, r});
    g->asked = true;
  } else if (auto* b = std::get_if<BisectionSearch>(&search_)) {
    if (const std::optional<double> f = b->next()) requests.push_back({*f, 0});
  } else {
    requests = std::get<StatisticalSearch>(search_).next();
  }
  return requests;
}

void CellSearch::answer(const RunRequest& r, double fraction, std::optional<double> t90,
                        bool unstable) {
  const FlowClass flow = classify(fraction, spec_.thresholds);
  if (auto* b = std::get_if<BisectionSearch>(&search_)) {
    b->add({r.f, fraction, t90, flow, unstable});
  } else if (auto* st = std::get_if<StatisticalSearch>(&search_)) {
    std::optional<double> delay;
    if (t90) delay = *t90 - cell_.scene.t_vib;
    st->add(r, flow == FlowClass::total, unstable, delay);
  }
}

int CellSearch::settle(Store& store) const {
  if (const auto* b = std::get_if<BisectionSearch>(&search_)) {
    const FcritResult fc = b->result();
    store.finish_cell(cell_.index, &fc, spec_.fcrit.f_max);
    return static_cast<int>(fc.probes.size());
  }
  if (const auto* st = std::get_if<StatisticalSearch>(&search_)) {
    store.finish_statistical(cell_.index, st->result(), spec_.fcrit.f_max);
    return st->runs_requested();
  }
  store.finish_cell(cell_.index, nullptr, 0.0);
  return runs_per_cell(spec_);
}

}  // namespace hopperflow::sweeps
