#include "sweeps/shard.hpp"

#include <charconv>

#include "common/input_error.hpp"

namespace hopperflow::sweeps {
namespace {

bool parse_int(const std::string& s, int& out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && ptr == end;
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

std::vector<Cell> cells_of(const std::vector<Cell>& cells, const Shard& shard) {
  std::vector<Cell> out;
  for (const Cell& c : cells)
    if (shard.holds(c.index)) out.push_back(c);
  return out;
}

}  // namespace hopperflow::sweeps
