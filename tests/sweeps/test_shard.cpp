// Shards: parsing I/N and the split of a sweep's cells.
#include <algorithm>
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

TEST_CASE("the shards of a sweep partition its cells, each cell in exactly one",
          "[sweeps][shard]") {
  std::vector<Cell> cells(13);
  for (int k = 0; k < 13; ++k) cells[static_cast<std::size_t>(k)].index = k;
  for (int n : {1, 2, 4, 5, 13, 20}) {
    std::multiset<int> seen;
    for (int i = 0; i < n; ++i) {
      const std::vector<Cell> part = cells_of(cells, Shard{i, n}, "0d85b0c0003a2917");
      CHECK(part.size() <= static_cast<std::size_t>((13 + n - 1) / n));  // round robin: balanced
      CHECK(part.size() >= static_cast<std::size_t>(13 / n));
      CHECK(std::is_sorted(part.begin(), part.end(),
                           [](const Cell& a, const Cell& b) { return a.index < b.index; }));
      for (const Cell& c : part) seen.insert(c.index);
    }
    CHECK(seen.size() == 13);
    if (n == 4) {  // shuffled: shard 0 of 4 is not simply every fourth cell
      std::vector<int> first;
      for (const Cell& c : cells_of(cells, Shard{0, 4}, "0d85b0c0003a2917"))
        first.push_back(c.index);
      CHECK(first != std::vector<int>{0, 4, 8, 12});
      // Deterministic: the same split every time, and another sweep's hash shuffles otherwise.
      std::vector<int> again, other;
      for (const Cell& c : cells_of(cells, Shard{0, 4}, "0d85b0c0003a2917"))
        again.push_back(c.index);
      for (const Cell& c : cells_of(cells, Shard{0, 4}, "5503bc0542a99ddf"))
        other.push_back(c.index);
      CHECK(again == first);
      CHECK(other != first);
    }
    for (int k = 0; k < 13; ++k) CHECK(seen.count(k) == 1);
  }
}
