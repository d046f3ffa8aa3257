#include "sweeps/binomial.hpp"

#include <algorithm>
#include <cmath>

namespace hopperflow::sweeps {

namespace {

// The p in (0, 1) where the decreasing function g(p) = target, by bisection.
template <class G>
double solve_decreasing(G&& g, double target) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 200 && hi - lo > 1e-12; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The continued fraction of I_x(a, b) (its even and odd terms), evaluated by the modified Lentz
// method; it converges fast for x < (a + 1) / (a + b + 2).
double beta_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  auto guard = [](double v) { return std::abs(v) < kTiny ? kTiny : v; };
  double c = 1.0, d = 1.0 / guard(1.0 - (a + b) * x / (a + 1.0)), h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    const double even = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 / guard(1.0 + even * d), c = guard(1.0 + even / c), h *= d * c;
    const double odd = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 / guard(1.0 + odd * d), c = guard(1.0 + odd / c);
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1.0) < 1e-15) break;
  }
  return h;
}

}  // namespace

double incomplete_beta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_fraction(a, b, x) / a;
  return 1.0 - front * beta_fraction(b, a, 1.0 - x) / b;
}

namespace {

// The q-quantile of Beta(a, b).
double beta_quantile(double a, double b, double q) {
  return solve_decreasing([&](double p) { return 1.0 - incomplete_beta(a, b, p); }, 1.0 - q);
}

// k / n and the central interval whose ends are the tail quantiles of Beta(lo_a, lo_b) and
// Beta(hi_a, hi_b), at 0 when k = 0 and at 1 when k = n.
BinomialEstimate central(int k, int n, double confidence, double lo_a, double lo_b, double hi_a,
                         double hi_b) {
  if (n <= 0) return {std::nan(""), std::nan(""), std::nan("")};
  const double tail = 0.5 * (1.0 - confidence);
  BinomialEstimate e;
  e.p = static_cast<double>(k) / n;
  e.lo = k == 0 ? 0.0 : beta_quantile(lo_a, lo_b, tail);
  e.hi = k == n ? 1.0 : beta_quantile(hi_a, hi_b, 1.0 - tail);
  return e;
}

}  // namespace

// The exact interval's ends are Beta quantiles: P(X >= k | lo) = tail is I_lo(k, n - k + 1) = tail,
// P(X <= k | hi) = tail is I_hi(k + 1, n - k) = 1 - tail.
BinomialEstimate clopper_pearson(int k, int n, double confidence) {
  return central(k, n, confidence, k, n - k + 1.0, k + 1.0, n - k);
}

BinomialEstimate jeffreys(int k, int n, double confidence) {
  return central(k, n, confidence, k + 0.5, n - k + 0.5, k + 0.5, n - k + 0.5);
}

}  // namespace hopperflow::sweeps
