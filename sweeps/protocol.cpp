#include "sweeps/protocol.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string_view>

#include "common/median.hpp"

namespace hopperflow::sweeps {
namespace {

constexpr double kZeroLine = -1.0;  // 0 on the line of draws: below every bracket
constexpr double kInfLine = std::numeric_limits<double>::infinity();

double on_line(const BisectionDraw& d) {
  return d.kind == BisectionDraw::zero       ? kZeroLine
         : d.kind == BisectionDraw::infinite ? kInfLine
                                             : 0.5 * (d.lo + d.hi);
}

// The q-quantile of sorted values by the inverse of the empirical distribution (the smallest
// value with at least q of the draws at or below it).
double quantile(const std::vector<double>& sorted, double q) {
  const auto n = static_cast<double>(sorted.size());
  const auto i = static_cast<std::size_t>(std::max(0.0, std::ceil(q * n - 1e-9) - 1.0));
  return sorted[std::min(i, sorted.size() - 1)];
}

std::string hz(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

}  // namespace

namespace {

// A reader of the paper's notation over one string: each method consumes what it reads and
// fails without consuming.
class NotationReader {
 public:
  explicit NotationReader(std::string_view text) : rest_(text) {}
  bool done() const { return rest_.empty(); }
  bool literal(std::string_view word) {
    if (rest_.substr(0, word.size()) != word) return false;
    rest_.remove_prefix(word.size());
    return true;
  }
  // A non-negative number of Hz, as the paper writes them (digits, an optional fraction).
  std::optional<double> number() {
    if (rest_.empty() || !std::isdigit(static_cast<unsigned char>(rest_.front())))
      return std::nullopt;
    double v = 0.0;
    const auto [end, ec] = std::from_chars(rest_.data(), rest_.data() + rest_.size(), v);
    if (ec != std::errc()) return std::nullopt;
    rest_.remove_prefix(static_cast<std::size_t>(end - rest_.data()));
    return v;
  }
  bool dash() { return literal("\u2013") || literal("-"); }

 private:
  std::string_view rest_;
};

}  // namespace

// value := "0" | F "–" F [", c" F] | "∞(" F ")", a dash an en dash or a hyphen; nothing else.
std::optional<BisectionDraw> read_paper_value(const std::string& text) {
  if (text == "0") return BisectionDraw{BisectionDraw::zero, 0.0, 0.0};
  NotationReader in(text);
  if (in.literal("\u221e(")) {
    const auto f = in.number();
    if (!f || !in.literal(")") || !in.done()) return std::nullopt;
    return BisectionDraw{BisectionDraw::infinite, *f, *f};
  }
  const auto lo = in.number();
  if (!lo || !in.dash()) return std::nullopt;
  const auto hi = in.number();
  if (!hi || *hi < *lo) return std::nullopt;
  if (in.literal(", c")) {  // Table 4's "circa": slower, at this f
    const auto c = in.number();
    if (!c) return std::nullopt;
  }
  if (!in.done()) return std::nullopt;
  return BisectionDraw{BisectionDraw::bracket, *lo, *hi};
}

PaperComparison compare_with_paper(const std::vector<BisectionDraw>& ours,
                                   const BisectionDraw& paper, double f_max) {
  PaperComparison c;
  if (ours.empty()) return c;
  std::vector<double> line;
  line.reserve(ours.size());
  for (const BisectionDraw& d : ours) line.push_back(on_line(d));
  std::sort(line.begin(), line.end());
  const auto n = static_cast<double>(line.size());
  c.p5 = quantile(line, 0.05), c.p95 = quantile(line, 0.95);
  // The paper's value as a range of our line: 0 is the zero atom; ∞(F) is everything from F up
  // (our draws above F did not discharge totally up to F either); a bracket its midpoint.
  double below = 0.0, at = 0.0;
  for (const double x : line) {
    if (paper.kind == BisectionDraw::zero) {
      at += x == kZeroLine ? 1.0 : 0.0;
    } else if (paper.kind == BisectionDraw::infinite) {
      const bool beyond = x == kInfLine || (x > paper.lo && paper.lo < f_max);
      (beyond ? at : below) += 1.0;
    } else {
      const double m = 0.5 * (paper.lo + paper.hi);
      below += x < m ? 1.0 : 0.0, at += x == m ? 1.0 : 0.0;
    }
  }
  c.percentile = 100.0 * (below + 0.5 * at) / n;
  c.share = at / n;
  if (paper.kind == BisectionDraw::bracket) {
    const double m = 0.5 * (paper.lo + paper.hi);
    c.agrees = c.p5 <= m && m <= c.p95;
  } else {
    c.agrees = c.share >= 0.05 - 1e-12;
  }
  return c;
}

std::string draws_text(const std::vector<BisectionDraw>& ours, double f_max) {
  int zero = 0, infinite = 0;
  std::vector<double> mids;
  double lo = kInfLine, hi = -kInfLine;
  for (const BisectionDraw& d : ours) {
    if (d.kind == BisectionDraw::zero) ++zero;
    if (d.kind == BisectionDraw::infinite) ++infinite;
    if (d.kind != BisectionDraw::bracket) continue;
    mids.push_back(0.5 * (d.lo + d.hi));
    lo = std::min(lo, d.lo), hi = std::max(hi, d.hi);
  }
  std::string out;
  auto part = [&](const std::string& s) {
    if (!out.empty()) out += " \u00b7 ";
    out += s;
  };
  if (zero > 0) part("0 \u00d7" + std::to_string(zero));
  if (!mids.empty())
    part(hz(lo) + "\u2013" + hz(hi) + " \u00d7" + std::to_string(mids.size()) + " (median " +
         hz(median_of(mids)) + ")");
  if (infinite > 0) part("\u221e(" + hz(f_max) + ") \u00d7" + std::to_string(infinite));
  return out;
}

std::string comparison_text(const PaperComparison& c) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "pct %.0f: %s", c.percentile, c.agrees ? "yes" : "no");
  return buf;
}

}  // namespace hopperflow::sweeps
