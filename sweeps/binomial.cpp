#include "sweeps/binomial.hpp"

#include <algorithm>
#include <cmath>

namespace hopperflow::sweeps {

namespace {

// P(X <= k) for X ~ Binomial(n, p), 0 < p < 1, by summing the terms in log space.
double binomial_cdf(int k, int n, double p) {
  if (k < 0) return 0.0;
  if (k >= n) return 1.0;
  double sum = 0.0;
  for (int j = 0; j <= k; ++j)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0) +
                    j * std::log(p) + (n - j) * std::log1p(-p));
  return std::min(1.0, sum);
}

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

BinomialEstimate clopper_pearson(int k, int n, double confidence) {
  if (n <= 0) return {std::nan(""), std::nan(""), std::nan("")};
  const double tail = 0.5 * (1.0 - confidence);
  BinomialEstimate e;
  e.p = static_cast<double>(k) / n;
  // lo: P(X >= k | lo) = tail; hi: P(X <= k | hi) = tail. Both tails fall as p falls / rises.
  e.lo = k == 0 ? 0.0
                : solve_decreasing([&](double p) { return binomial_cdf(k - 1, n, p); }, 1.0 - tail);
  e.hi = k == n ? 1.0 : solve_decreasing([&](double p) { return binomial_cdf(k, n, p); }, tail);
  return e;
}

BinomialEstimate jeffreys(int k, int n, double confidence) {
  if (n <= 0) return {std::nan(""), std::nan(""), std::nan("")};
  const double tail = 0.5 * (1.0 - confidence), a = k + 0.5, b = n - k + 0.5;
  // The posterior's upper tail 1 - I_p(a, b) falls as p rises.
  auto upper_tail = [&](double p) { return 1.0 - incomplete_beta(a, b, p); };
  BinomialEstimate e;
  e.p = static_cast<double>(k) / n;
  e.lo = k == 0 ? 0.0 : solve_decreasing(upper_tail, 1.0 - tail);
  e.hi = k == n ? 1.0 : solve_decreasing(upper_tail, tail);
  return e;
}

}  // namespace hopperflow::sweeps
