// A shard: the I-th of N deterministic parts of a sweep, split by cell so that a cell's bisection
// stays in one shard. Cell k belongs to shard k mod N (round robin over the cell order, which
// spreads the cheap and the expensive corners of the matrix over the shards).
#pragma once

#include <string>
#include <vector>

#include "sweeps/sweep_spec.hpp"

namespace hopperflow::sweeps {

struct Shard {
  int index = 0;  // I, 0-based
  int count = 1;  // N; 1 is the whole sweep
  bool whole() const { return count == 1; }
  bool holds(int cell) const { return cell % count == index; }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
  bool operator==(const Shard&) const = default;
};

// Parses "I/N" with 0 <= I < N; throws InputError naming `field` otherwise.
Shard parse_shard(const std::string& text, const std::string& field = "--shard");

// The cells of the sweep that belong to the shard, in sweep order.
std::vector<Cell> cells_of(const std::vector<Cell>& cells, const Shard& shard);

}  // namespace hopperflow::sweeps
