// Neighbour search: the cell list finds exactly the pairs the O(N^2) oracle finds.
#include <catch2/catch.hpp>
#include <set>

#include "dem/neighbour_list.hpp"
#include "dem/random.hpp"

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

TEST_CASE("cell list copes with a particle far away from the rest", "[dem][neighbours]") {
  Particles<2> p = random_cloud<2>(200, 10e-4, 7);
  p.add(999, Vec<2>(5.0, -3.0), 0.5e-4, 900.0, 0);  // metres away
  CHECK(as_set<2>(cell_list_pairs(p, 0.01, 1e-5)) == as_set<2>(brute_force_pairs(p, 0.01, 1e-5)));
}
