// Neighbour search: the cell list finds exactly the pairs the O(N^2) oracle finds.
#include <catch2/catch.hpp>
#include <set>

#include "dem/hopper.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/random.hpp"
#include "dem/system.hpp"

using namespace hopperflow::dem;

namespace {

template <int Dim>
Particles<Dim> random_cloud(int n, double box, std::uint64_t seed) {
  Particles<Dim> p;
  Random rng(seed);
  for (int i = 0; i < n; ++i) {
    Vec<Dim> x;
    for (int d = 0; d < Dim; ++d) x[d] = rng.uniform(0.0, box);
    p.add(i, x, rng.uniform(0.45e-4, 0.5e-4), 900.0, 0);
  }
  return p;
}

template <int Dim>
std::set<std::pair<int, int>> as_set(const std::vector<Pair<Dim>>& pairs) {
  std::set<std::pair<int, int>> s;
  for (const auto& pr : pairs) s.insert({pr.i, pr.j});
  return s;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("cell list equals brute force", "[dem][neighbours]", ((int Dim), Dim), 2,
                       3) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Particles<Dim> p = random_cloud<Dim>(Dim == 2 ? 600 : 1500, 30e-4, seed);
    const auto fast = cell_list_pairs(p, 0.01, 1e-5);
    const auto slow = brute_force_pairs(p, 0.01, 1e-5);
    REQUIRE(slow.size() > 100);
    CHECK(fast.size() == slow.size());
    CHECK(as_set<Dim>(fast) == as_set<Dim>(slow));
  }
}

TEST_CASE("cell list: a list and arrays kept from search to search hold nothing of the last one",
          "[dem][neighbours]") {
  // A rebuild writes over the list and the arrays of the one before: a large cloud, then a
  // smaller and a sparser one, on one and two threads, each must come out as if searched afresh.
  CellListScratch<3> scratch;
  std::vector<Pair<3>> out(5000, Pair<3>{7, 3, Vec<3>::Constant(1.0)});  // stale entries
  const struct {
    int n;
    double box;
    int threads;
  } clouds[] = {{3000, 30e-4, 1}, {2500, 60e-4, 2}, {1500, 30e-4, 2},
                {800, 30e-4, 2},  {1, 30e-4, 1},    {400, 5e-4, 1}};
  std::uint64_t seed = 11;
  for (const auto& c : clouds) {
    const Particles<3> p = random_cloud<3>(c.n, c.box, ++seed);
    cell_list_pairs(p, 0.01, 1e-5, out, scratch, c.threads);
    const auto fresh = brute_force_pairs(p, 0.01, 1e-5);
    REQUIRE(out.size() == fresh.size());
    for (std::size_t k = 0; k < out.size(); ++k) {
      CHECK(out[k].i == fresh[k].i);
      CHECK(out[k].j == fresh[k].j);
      CHECK(out[k].delta_t.squaredNorm() == 0.0);
    }
  }
}

TEST_CASE("cell list copes with a particle far away from the rest", "[dem][neighbours]") {
  Particles<2> p = random_cloud<2>(200, 10e-4, 7);
  p.add(999, Vec<2>(5.0, -3.0), 0.5e-4, 900.0, 0);  // metres away
  CHECK(as_set<2>(cell_list_pairs(p, 0.01, 1e-5)) == as_set<2>(brute_force_pairs(p, 0.01, 1e-5)));
}

TEST_CASE("pair_counts: the list's entries within reach and touching, as the pair pass sees them",
          "[dem][neighbours]") {
  SystemSettings set = system_settings(Scene{});
  set.cohesion_range = 0.02;  // r_c = 0.02 r for two spheres of radius r
  const double r = 0.5e-4, r_c = 0.02 * r;
  set.skin = 10.0 * r_c;
  System<3> sys(set);
  auto add_pair = [&](int id, double x, double gap) {  // gap < 0: overlap
    sys.add_particle(id, make_vec<3>(x, 0.0, 0.0), r, 900.0, 0);
    sys.add_particle(id + 1, make_vec<3>(x + 2.0 * r + gap, 0.0, 0.0), r, 900.0, 0);
  };
  add_pair(0, 0.0, -0.01 * r);        // touching
  add_pair(2, 10.0 * r, 0.5 * r_c);   // apart, within the cohesion range
  add_pair(4, 20.0 * r, 2.0 * r_c);   // beyond reach, within the skin
  add_pair(6, 30.0 * r, 20.0 * r_c);  // beyond the skin: not in the list
  sys.step(1e-9);                     // builds the lists; nothing moves measurably
  REQUIRE(sys.pairs().size() == 3);
  const auto counts = sys.pair_counts();
  CHECK(counts.within == 2);
  CHECK(counts.touching == 1);
}
