#include "sweeps/shard.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>

#include "common/input_error.hpp"

namespace hopperflow::sweeps {
namespace {

bool parse_int(const std::string& s, int& out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && ptr == end;
}

// splitmix64's finalizer: every input bit reaches every output bit.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

Shard parse_shard(const std::string& text, const std::string& field) {
  const auto slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !parse_int(text.substr(0, slash), s.index) ||
      !parse_int(text.substr(slash + 1), s.count))
    throw InputError(field, "'" + text + "' is not I/N (e.g. 0/4: the first of four shards)");
  if (s.count < 1) throw InputError(field, "N must be >= 1 in '" + text + "'");
  if (s.index < 0 || s.index >= s.count)
    throw InputError(field, "I must satisfy 0 <= I < N in '" + text + "'");
  return s;
}

std::vector<Cell> cells_of(const std::vector<Cell>& cells, const Shard& shard,
                           const std::string& sweep_hash) {
  const std::uint64_t seed = std::stoull(fnv1a_hex(sweep_hash), nullptr, 16);
  std::vector<std::pair<std::uint64_t, std::size_t>> order;
  for (std::size_t k = 0; k < cells.size(); ++k)
    order.emplace_back(
        mix(seed + 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(cells[k].index)), k);
  std::sort(order.begin(), order.end());
  std::vector<std::size_t> mine;
  for (std::size_t r = 0; r < order.size(); ++r)
    if (static_cast<int>(r % static_cast<std::size_t>(shard.count)) == shard.index)
      mine.push_back(order[r].second);
  std::sort(mine.begin(), mine.end());
  std::vector<Cell> out;
  out.reserve(mine.size());
  for (std::size_t k : mine) out.push_back(cells[k]);
  return out;
}

}  // namespace hopperflow::sweeps
