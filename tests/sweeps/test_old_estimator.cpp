// The validation of tests/sweeps/test_statistical.cpp is one the earlier estimator fails: a
// logistic P(total | f) rising from 0 to 1 with independent runs (search version 1, written
// again here as a reference, without its design effect, which only widened its intervals by
// up to 2) fitted to the runs the current search chooses on the plateau generator. Its P_max
// interval misses the plateau in two cells of five, where the onset model's covers it.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "dem/random.hpp"
#include "sweeps/synthetic.hpp"

using namespace hopperflow;
using namespace hopperflow::sweeps;

namespace {

struct Interval {
  double lo = 0.0, hi = 0.0;
};

// The earlier model: P = logistic((f - f_c) / w), flat prior on f_c over [0, 2 f_max], w
// log-uniform over [f_max / 300, f_max / 2]; the central interval of P(f_max) from the grid
// posterior.
Interval old_p_max(const std::vector<RunOutcome>& runs, double f_max, double confidence) {
  struct Node {
    double p_max, log_post;
  };
  std::vector<Node> nodes;
  for (int i = 0; i <= 300; ++i)
    for (int j = 0; j < 16; ++j) {
      const double f_c = 2.0 * f_max * i / 300.0;
      const double w = f_max / 300.0 * std::pow(150.0, j / 15.0);
      double ll = 0.0;
      for (const RunOutcome& r : runs) {
        if (r.unstable) continue;
        const double p = std::clamp(logistic((r.request.f - f_c) / w), 1e-12, 1.0 - 1e-12);
        ll += r.total ? std::log(p) : std::log1p(-p);
      }
      nodes.push_back({logistic((f_max - f_c) / w), ll});
    }
  double top = -INFINITY;
  for (const Node& n : nodes) top = std::max(top, n.log_post);
  std::sort(nodes.begin(), nodes.end(),
            [](const Node& a, const Node& b) { return a.p_max < b.p_max; });
  double total = 0.0;
  for (Node& n : nodes) total += n.log_post = std::exp(n.log_post - top);
  const double tail = 0.5 * (1.0 - confidence) * total;
  Interval out{nodes.front().p_max, nodes.back().p_max};
  double cum = 0.0;
  bool low = false;
  for (const Node& n : nodes) {
    cum += n.log_post;
    if (!low && cum >= tail) out.lo = n.p_max, low = true;
    if (cum >= total - tail) {
      out.hi = n.p_max;
      break;
    }
  }
  return out;
}

}  // namespace

TEST_CASE("the earlier 0-to-1 logistic fails the plateau coverage the onset model passes",
          "[sweeps][statistical][coverage]") {
  const StatisticalSettings s;
  dem::Random rng(12);
  int cells = 0, old_covered = 0, new_covered = 0;
  for (int k = 0; k < 150; ++k) {
    SyntheticCell cell(Generator::plateau, rng, 150.0, s.level);
    StatisticalSearch search(s, 150.0, 5.0);
    std::vector<RunOutcome> runs;
    for (std::vector<RunRequest> round = search.next(); !round.empty(); round = search.next())
      for (const RunRequest& r : round) {
        const bool total = cell.total(r.f, r.replicate, rng);
        search.add(r, total, false);
        runs.push_back({r, total, false, {}});
      }
    const StatisticalResult now = search.result();
    const Interval before = old_p_max(runs, 150.0, s.confidence);
    const double truth = cell.p_max();
    ++cells;
    old_covered += before.lo <= truth && truth <= before.hi ? 1 : 0;
    new_covered += now.p_max.lo - 1e-9 <= truth && truth <= now.p_max.hi + 1e-9 ? 1 : 0;
  }
  INFO("P_max covered: earlier model " << old_covered << "/" << cells << ", onset model "
                                       << new_covered << "/" << cells);
  // The floor of test_statistical.cpp: the onset model passes it, the earlier model does not
  // (it measured 92/150 against 139/150, five standard errors below the floor).
  CHECK(new_covered >= 0.8 * cells);
  CHECK(old_covered < 0.7 * cells);
}
