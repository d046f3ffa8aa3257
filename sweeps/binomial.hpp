// Intervals of a probability from k successes in n independent trials: the exact
// (Clopper-Pearson) interval, and the Jeffreys interval, the central interval of the posterior
// Beta(k + 1/2, n - k + 1/2) (Brown, Cai & DasGupta 2001, Statistical Science 16:101), with its
// ends at 0 when k = 0 and at 1 when k = n as they recommend.
#pragma once

namespace hopperflow::sweeps {

// k / n and its central interval of the given confidence; every bound NaN when n = 0.
struct BinomialEstimate {
  double p = 0.0, lo = 0.0, hi = 0.0;
};
BinomialEstimate clopper_pearson(int k, int n, double confidence);
BinomialEstimate jeffreys(int k, int n, double confidence);

// The regularized incomplete beta function I_x(a, b), a, b > 0, x in [0, 1]: the distribution
// function of Beta(a, b) at x.
double incomplete_beta(double a, double b, double x);

}  // namespace hopperflow::sweeps
