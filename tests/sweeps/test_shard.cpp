// Shards: parsing I/N and the split of a sweep's cells.
#include <catch2/catch.hpp>

#include <set>

#include "common/input_error.hpp"
#include "sweeps/shard.hpp"

using hopperflow::InputError;
using namespace hopperflow::sweeps;

TEST_CASE("shard I/N parses and refuses what is not a shard", "[sweeps][shard]") {
  CHECK(parse_shard("0/4") == Shard{0, 4});
  CHECK(parse_shard("3/4") == Shard{3, 4});
  CHECK(parse_shard("0/1").whole());
  for (const char* bad : {"4/4", "-1/4", "1/0", "1", "a/4", "1/4x", "/4", "1/", ""})
    CHECK_THROWS_WITH(parse_shard(bad), Catch::Contains("--shard"));
}

TEST_CASE("the shards of a sweep partition its cells, each cell in exactly one", "[sweeps][shard]") {
  std::vector<Cell> cells(13);
  for (int k = 0; k < 13; ++k) cells[static_cast<std::size_t>(k)].index = k;
  for (int n : {1, 2, 4, 5, 13, 20}) {
    std::multiset<int> seen;
    for (int i = 0; i < n; ++i) {
      const std::vector<Cell> part = cells_of(cells, Shard{i, n});
      CHECK(part.size() <= static_cast<std::size_t>((13 + n - 1) / n));  // round robin: balanced
      for (const Cell& c : part) seen.insert(c.index);
    }
    CHECK(seen.size() == 13);
    for (int k = 0; k < 13; ++k) CHECK(seen.count(k) == 1);
  }
}
