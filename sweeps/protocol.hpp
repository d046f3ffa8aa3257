// The comparison with the paper (SPEC section 4, "Agreement with the paper"): each Table 4 entry
// is one packing's bisection, a draw, so it is placed in the distribution of what the same
// protocol (the bisection method) gives on many of our packings. The paper's value agrees when it
// lies in the central 90 % of our draws: "0" when at least 5 % of them are 0, "∞(F)" when at
// least 5 % give no total discharge up to F, a bracket lo–hi when its midpoint lies between our
// 5th and 95th percentiles. Every value's percentile is reported.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace hopperflow::sweeps {

// One packing's bisection: 0, a bracket lo–hi (Hz) or infinite up to f_max.
struct BisectionDraw {
  enum Kind { zero, bracket, infinite } kind = zero;
  double lo = 0.0, hi = 0.0;  // Hz, kind bracket
};

// A Table 4 value in the paper's notation: "0", "lo–hi" (lo <= hi, Hz) with an optional ", cF",
// "∞(F)"; none for anything else.
std::optional<BisectionDraw> read_paper_value(const std::string& text);

struct PaperComparison {
  // The mid-rank percentile of the paper's value among our draws (0-100): a bracket by its
  // midpoint; 0 by the draws that are 0; ∞(F) by those with no total discharge up to F.
  double percentile = 0.0;
  double share = 0.0;          // 0 and ∞(F): the share of our draws that are that value
  double p5 = 0.0, p95 = 0.0;  // our 5th and 95th percentiles (Hz; -1 for 0, inf for infinite)
  bool agrees = false;
};
PaperComparison compare_with_paper(const std::vector<BisectionDraw>& ours,
                                   const BisectionDraw& paper, double f_max);

// Our draws summarised: "0 ×2 · 25–140 ×9 (median 67) · ∞ ×5".
std::string draws_text(const std::vector<BisectionDraw>& ours, double f_max);
// The comparison as a table entry: "pct 41: yes".
std::string comparison_text(const PaperComparison& c);

}  // namespace hopperflow::sweeps
