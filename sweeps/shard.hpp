// A shard: the I-th of N deterministic parts of a sweep, split by cell so that a cell's bisection
// stays in one shard. The cells are dealt round robin in a fixed shuffled order (by a hash of the
// sweep's hash and the cell index): shards differ by at most one cell, and a shard does not
// take a whole row or column of the matrix, whose cells tend to cost alike.
#pragma once

#include <string>
#include <vector>

#include "sweeps/sweep_spec.hpp"

namespace hopperflow::sweeps {

struct Shard {
  int index = 0;  // I, 0-based
  int count = 1;  // N; 1 is the whole sweep
  bool whole() const { return count == 1; }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
  bool operator==(const Shard&) const = default;
};

// Parses "I/N" with 0 <= I < N; throws InputError naming `field` otherwise.
Shard parse_shard(const std::string& text, const std::string& field = "--shard");

// The cells of the sweep (with hash `sweep_hash`) that belong to the shard, in sweep order.
std::vector<Cell> cells_of(const std::vector<Cell>& cells, const Shard& shard,
                           const std::string& sweep_hash);

}  // namespace hopperflow::sweeps
