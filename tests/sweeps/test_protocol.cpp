// The comparison with the paper (SPEC section 4): a paper value placed among our packings'
// bisections, agreeing only inside the central 90 % of them, however wide our spread.
#include <catch2/catch.hpp>

#include "sweeps/protocol.hpp"

using namespace hopperflow::sweeps;

namespace {
std::vector<BisectionDraw> draws(int zero, const std::vector<double>& mids, int infinite) {
  std::vector<BisectionDraw> out(static_cast<std::size_t>(zero));
  for (const double m : mids) out.push_back({BisectionDraw::bracket, m - 2.5, m + 2.5});
  for (int i = 0; i < infinite; ++i) out.push_back({BisectionDraw::infinite, 150.0, 150.0});
  return out;
}
}  // namespace

TEST_CASE("the paper's notation is read as a draw", "[sweeps][protocol]") {
  CHECK(read_paper_value("0")->kind == BisectionDraw::zero);
  const auto b = read_paper_value("60\u201370, c65");
  REQUIRE(b);
  CHECK(b->kind == BisectionDraw::bracket);
  CHECK(b->lo == 60.0);
  CHECK(b->hi == 70.0);
  const auto inf = read_paper_value("\u221e(90)");
  REQUIRE(inf);
  CHECK(inf->kind == BisectionDraw::infinite);
  CHECK(inf->lo == 90.0);
  CHECK_FALSE(read_paper_value("flows").has_value());
  // The whole string is the notation, or nothing is read.
  const auto fraction = read_paper_value("10.5-12");  // a hyphen for the dash, a fraction of Hz
  REQUIRE(fraction);
  CHECK(fraction->lo == 10.5);
  CHECK(fraction->hi == 12.0);
  for (const char* bad :
       {"", "60\u2013", "\u201370", "60\u201370x", "70\u201360", "60 \u2013 70", "60\u201370, c",
        "60\u201370, d65", "\u221e(90", "\u221e(x)", "\u221e(90) ", "-60\u201370", "c65", "00"}) {
    INFO("'" << bad << "'");
    CHECK_FALSE(read_paper_value(bad).has_value());
  }
}

TEST_CASE("a bracket agrees when its midpoint lies between our 5th and 95th percentiles",
          "[sweeps][protocol]") {
  // 20 draws: midpoints 10, 20, ..., 200 -> the 5th percentile is 10, the 95th 190.
  std::vector<double> mids;
  for (int i = 1; i <= 20; ++i) mids.push_back(10.0 * i);
  const auto ours = draws(0, mids, 0);
  const PaperComparison in = compare_with_paper(ours, {BisectionDraw::bracket, 60, 70}, 300);
  CHECK(in.agrees);
  CHECK(in.p5 == 10.0);
  CHECK(in.p95 == 190.0);
  CHECK(in.percentile == Approx(100.0 * 6 / 20));  // below 65: 10..60
  CHECK_FALSE(compare_with_paper(ours, {BisectionDraw::bracket, 195, 205}, 300).agrees);
  CHECK_FALSE(compare_with_paper(ours, {BisectionDraw::bracket, 0, 8}, 300).agrees);
}

TEST_CASE("0 and infinity agree when at least 5 % of our bisections give them",
          "[sweeps][protocol]") {
  const auto one_zero = draws(1, std::vector<double>(15, 60.0), 0);  // 1 of 16: 6 %
  CHECK(compare_with_paper(one_zero, {BisectionDraw::zero, 0, 0}, 150).agrees);
  const auto no_zero = draws(0, std::vector<double>(16, 60.0), 0);
  const PaperComparison c = compare_with_paper(no_zero, {BisectionDraw::zero, 0, 0}, 150);
  CHECK_FALSE(c.agrees);
  CHECK(c.percentile == 0.0);
  // ∞(90): our draws above 90 Hz did not discharge totally up to 90 either.
  const auto high = draws(0, {40, 50, 95, 120}, 0);
  const PaperComparison i90 = compare_with_paper(high, {BisectionDraw::infinite, 90, 90}, 150);
  CHECK(i90.agrees);
  CHECK(i90.share == 0.5);
  // ∞(150) at our f_max: only our infinite draws count.
  CHECK_FALSE(compare_with_paper(high, {BisectionDraw::infinite, 150, 150}, 150).agrees);
  CHECK(compare_with_paper(draws(0, {40}, 1), {BisectionDraw::infinite, 150, 150}, 150).agrees);
}

TEST_CASE("a wide spread of ours is not agreement by itself", "[sweeps][protocol]") {
  // Every one of our packings infinite: neither a 0 nor a bracket of the paper lies among them,
  // however wide an interval of f_crit would be.
  const auto split = draws(0, {}, 16);
  CHECK_FALSE(compare_with_paper(split, {BisectionDraw::zero, 0, 0}, 150).agrees);
  CHECK_FALSE(compare_with_paper(split, {BisectionDraw::bracket, 60, 70}, 150).agrees);
}

TEST_CASE("our draws are summarised by kind", "[sweeps][protocol]") {
  CHECK(draws_text(draws(2, {20, 60, 100}, 1), 150) ==
        "0 \u00d72 \u00b7 18\u2013102 \u00d73 (median 60) \u00b7 \u221e(150) \u00d71");
}
