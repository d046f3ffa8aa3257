// The axes of the PNG line plots: ticks that cover the data whatever its spread.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "render/line_plot.hpp"

namespace {
// Ticks evenly spaced, increasing, about six of them, covering [lo, hi].
void check_ticks(double lo, double hi) {
  const std::vector<double> t = hopperflow::render::axis_ticks(lo, hi);
  INFO("data " << lo << " to " << hi << ": " << t.size() << " ticks");
  REQUIRE(t.size() >= 2);
  CHECK(t.size() <= 13);
  CHECK(t.front() <= lo);
  CHECK(t.back() >= hi);
  for (std::size_t k = 1; k < t.size(); ++k) CHECK(t[k] > t[k - 1]);
}
}  // namespace

TEST_CASE("axis ticks cover an ordinary range in nice steps", "[render]") {
  const std::vector<double> t = hopperflow::render::axis_ticks(0.3, 9.7);
  CHECK(t == std::vector<double>{0, 2, 4, 6, 8, 10});
  check_ticks(-3.2, 17.0);
  check_ticks(1e-7, 3e-7);
}

// One value, or two a rounding apart (y and y * N / N), as a one-size `bench scaling` plots: the
// ticks once came a femtometre apart at 28, finer than the doubles there, and the grid never ended.
TEST_CASE("axis ticks of one value, or of two a rounding apart", "[render]") {
  const double y = 28.08245;
  check_ticks(y, y);
  check_ticks(y, std::nextafter(y, 100.0));
  check_ticks(3e7, std::nextafter(3e7, 1e8));
  check_ticks(-5.0, -5.0);
  const std::vector<double> one = hopperflow::render::axis_ticks(y, y);
  CHECK(one.back() - one.front() >= 2.0);  // widened by 1 on each side
}

TEST_CASE("axis ticks of no data", "[render]") {
  const std::vector<double> t = hopperflow::render::axis_ticks(
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity());
  REQUIRE(!t.empty());
  CHECK(t.front() == 0.0);
  CHECK(t.back() == 1.0);
}
