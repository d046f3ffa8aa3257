// Neighbour search in layers (paper section 3.1, "zoning"): a cell list over the particles'
// bounding box finds candidate pairs; the pair list keeps those within a skin of touching
// (a Verlet list), rebuilt only when some particle has moved more than half the skin. The O(N^2)
// brute force is kept as the test oracle.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "dem/particles.hpp"
#include "dem/thread_balance.hpp"

namespace hopperflow::dem {

// A candidate pair (i < j by index at build time) and its tangential history.
template <int Dim>
struct Pair {
  int i = 0;
  int j = 0;
  Vec<Dim> delta_t = Vec<Dim>::Zero();  // accumulated tangential displacement, m
};

// Interaction reach of a pair beyond touching: the cohesion range r_c = range * mean radius.
inline double pair_reach(double r_i, double r_j, double cohesion_range) {
  return r_i + r_j + cohesion_range * 0.5 * (r_i + r_j);
}

// True if two bodies at x_i and x_j, of radii r_i and r_j, belong in the pair list: centres
// closer than reach + skin. The one test of the search and of its oracle (the same bits either
// way round: both sums and the squared distance are symmetric in i and j).
template <int Dim>
inline bool within(const Vec<Dim>& x_i, double r_i, const Vec<Dim>& x_j, double r_j,
                   double cohesion_range, double skin) {
  const double cut = pair_reach(r_i, r_j, cohesion_range) + skin;
  return (x_i - x_j).squaredNorm() < cut * cut;
}

// The same for particles i and j of p.
template <int Dim>
bool within(const Particles<Dim>& p, std::size_t i, std::size_t j, double cohesion_range,
            double skin) {
  return within<Dim>(p.x[i], p.radius[i], p.x[j], p.radius[j], cohesion_range, skin);
}

// The arrays of one search, kept from one rebuild to the next: a large bed's arrays (tens of MB
// at 10^5 particles) are then not allocated and faulted in, page by page, at every rebuild.
template <int Dim>
struct CellListScratch {
  std::vector<char> finite;
  std::vector<std::int64_t> cell_of;
  std::vector<int> start, fill, sorted;
  std::vector<Vec<Dim>> x_sorted;
  std::vector<double> r_sorted;
  std::vector<std::vector<int>> near;        // by thread: one particle's candidates
  std::vector<std::vector<Pair<Dim>>> part;  // by thread, from the second on: its pairs
};

// Cell list: bins particles into cubes of side >= the largest pair cutoff, then visits each
// cell and its neighbours once. Writes the pairs to `out` (its capacity kept), ordered by (i, j)
// index, whatever the number of threads that search.
// Over 80 lines: one algorithm in its order (bounding box, grid, counting sort, search, join);
// its pieces share the grid's lambdas, and split they would pass the whole grid around.
template <int Dim>
// NOLINTNEXTLINE(readability-function-size): see above
void cell_list_pairs(const Particles<Dim>& p, double cohesion_range, double skin,
                     std::vector<Pair<Dim>>& out, CellListScratch<Dim>& scratch, int threads = 1,
                     ThreadBalance* balance = nullptr) {
  out.clear();
  const std::size_t n = p.size();
  if (n < 2) return;
  // Particles with a non-finite position (an unstable run about to stop) take part in no pair.
  std::vector<char>& finite = scratch.finite;
  finite.resize(n);
  double r_max = 0.0;
  Vec<Dim> lo = Vec<Dim>::Constant(std::numeric_limits<double>::max());
  Vec<Dim> hi = Vec<Dim>::Constant(std::numeric_limits<double>::lowest());
  for (std::size_t i = 0; i < n; ++i) {
    finite[i] = p.x[i].allFinite();
    if (!finite[i]) continue;
    r_max = std::max(r_max, p.radius[i]);
    lo = lo.cwiseMin(p.x[i]);
    hi = hi.cwiseMax(p.x[i]);
  }
  if (!(r_max > 0.0)) return;
  double cell = pair_reach(r_max, r_max, cohesion_range) + skin;
  // Keep the grid bounded even if a particle strays far away (cells just grow).
  std::int64_t dims[3] = {1, 1, 1};
  for (;;) {
    std::int64_t total = 1;
    for (int d = 0; d < Dim; ++d) {
      dims[d] = static_cast<std::int64_t>((hi[d] - lo[d]) / cell) + 1;
      total *= dims[d];
    }
    if (total <= std::int64_t{4} * static_cast<std::int64_t>(n) + 64) break;
    cell *= 1.5;
  }
  auto coord = [&](std::size_t i, int d) {
    return std::min<std::int64_t>(dims[d] - 1,
                                  static_cast<std::int64_t>((p.x[i][d] - lo[d]) / cell));
  };
  auto index = [&](const std::int64_t c[3]) { return (c[2] * dims[1] + c[1]) * dims[0] + c[0]; };
  const std::int64_t total = dims[0] * dims[1] * dims[2];
  // Counting sort of particles by cell.
  std::vector<std::int64_t>& cell_of = scratch.cell_of;
  std::vector<int>& start = scratch.start;
  cell_of.resize(n);
  start.assign(static_cast<std::size_t>(total) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t c[3] = {0, 0, 0};
    if (finite[i])
      for (int d = 0; d < Dim; ++d) c[d] = coord(i, d);
    cell_of[i] = index(c);
    ++start[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  for (std::int64_t c = 0; c < total; ++c) start[c + 1] += start[c];
  std::vector<int>& sorted = scratch.sorted;
  sorted.resize(n);
  scratch.fill.assign(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted[scratch.fill[cell_of[i]]++] = static_cast<int>(i);
  // The positions and radii in cell order: a cell's candidates are read in one stream.
  std::vector<Vec<Dim>>& x_sorted = scratch.x_sorted;
  std::vector<double>& r_sorted = scratch.r_sorted;
  x_sorted.resize(n);
  r_sorted.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    x_sorted[s] = p.x[static_cast<std::size_t>(sorted[s])];
    r_sorted[s] = p.radius[static_cast<std::size_t>(sorted[s])];
  }
  // Each thread searches a consecutive range of particles and keeps its pairs in order; the
  // ranges are joined in order, so the list is the same on any number of threads and any ranges
  // (with `balance`: shared by the threads' measured speed, particles per second).
  const int T = std::max(1, std::min(threads, static_cast<int>(n / 1024) + 1));
  std::vector<std::size_t> first(static_cast<std::size_t>(T) + 1, n);
  first[0] = 0;
  const bool measured = balance && balance->shares().size() == static_cast<std::size_t>(T);
  {
    const std::vector<double>& shares = measured ? balance->next_shares() : std::vector<double>{};
    double before = 0.0;
    for (std::size_t t = 1; t < static_cast<std::size_t>(T); ++t) {
      before += measured ? shares[t - 1] : 1.0 / T;
      first[t] = std::max(
          first[t - 1],
          std::min(n, static_cast<std::size_t>(std::llround(before * static_cast<double>(n)))));
    }
  }
  // Thread 0 writes to `out` itself; the others to their parts, joined after it.
  scratch.near.resize(static_cast<std::size_t>(T));
  scratch.part.resize(static_cast<std::size_t>(T));
  auto found_by = [&](std::size_t t) -> std::vector<Pair<Dim>>& {
    return t == 0 ? out : scratch.part[t];
  };
  // The neighbour cells of a row along x are consecutive in cell order, so each of the 3 (2D) or
  // 9 (3D) rows around a cell is one range of candidates. Each candidate is kept or not with no
  // branch (which half of them come later by index no predictor can learn), by within(), into a
  // buffer sized for all the rows at once (growing it row by row writes every new element once
  // more: docs/performance.md, "The search's buffer sized once").
  auto search = [&](std::size_t first, std::size_t last, std::vector<int>& near,
                    std::vector<Pair<Dim>>& found) {
    found.clear();
    const int* const sorted_at = sorted.data();
    const Vec<Dim>* const x_at = x_sorted.data();
    const double* const r_at = r_sorted.data();
    for (std::size_t i = first; i < last; ++i) {
      if (!finite[i]) continue;
      std::int64_t c[3] = {0, 0, 0};
      for (int d = 0; d < Dim; ++d) c[d] = coord(i, d);
      const std::int64_t zr = Dim == 3 ? 1 : 0;
      const std::int64_t x0 = std::max<std::int64_t>(c[0] - 1, 0);
      const std::int64_t x1 = std::min<std::int64_t>(c[0] + 1, dims[0] - 1);
      std::size_t row_lo[9], row_hi[9];  // the rows' candidates, in cell order
      int rows = 0;
      std::size_t candidates = 0;
      for (std::int64_t z = std::max<std::int64_t>(c[2] - zr, 0);
           z <= std::min<std::int64_t>(c[2] + zr, dims[2] - 1); ++z)
        for (std::int64_t y = std::max<std::int64_t>(c[1] - 1, 0);
             y <= std::min<std::int64_t>(c[1] + 1, dims[1] - 1); ++y) {
          const std::int64_t lo_cell[3] = {x0, y, z}, hi_cell[3] = {x1, y, z};
          row_lo[rows] = static_cast<std::size_t>(start[static_cast<std::size_t>(index(lo_cell))]);
          row_hi[rows] =
              static_cast<std::size_t>(start[static_cast<std::size_t>(index(hi_cell)) + 1]);
          candidates += row_hi[rows] - row_lo[rows];
          ++rows;
        }
      if (near.size() < candidates) near.resize(2 * candidates);  // doubled: it rarely grows again
      int* const kept_at = near.data();
      const Vec<Dim> xi = p.x[i];
      const double ri = p.radius[i];
      const int self = static_cast<int>(i);
      std::size_t kept = 0;
      for (int row = 0; row < rows; ++row)
        for (std::size_t s = row_lo[row]; s < row_hi[row]; ++s) {
          const int j = sorted_at[s];
          const bool later = j > self;
          const bool close = within<Dim>(xi, ri, x_at[s], r_at[s], cohesion_range, skin);
          kept_at[kept] = j;
          kept += static_cast<std::size_t>(later & close);
        }
      std::sort(kept_at, kept_at + kept);
      for (std::size_t q = 0; q < kept; ++q) found.push_back({self, kept_at[q], Vec<Dim>::Zero()});
    }
  };
#pragma omp parallel for num_threads(T) if (T > 1) schedule(static, 1)
  for (int t = 0; t < T; ++t) {
    const std::size_t u = static_cast<std::size_t>(t);
    const auto start = std::chrono::steady_clock::now();
    // The search writes `found`'s header at every pair (and `near`'s when it grows), so it works
    // on vectors on this thread's stack, their buffers moved in and back out (capacity kept). Side
    // by side in scratch, the threads' headers share cache lines, which two cores writing them
    // would pass back and forth, and a large bed's search would be slower on two threads than on
    // one (docs/performance.md, "The rebuild on two threads").
    std::vector<int> near = std::move(scratch.near[u]);
    std::vector<Pair<Dim>> found = std::move(found_by(u));
    search(first[u], first[u + 1], near, found);
    scratch.near[u] = std::move(near);
    found_by(u) = std::move(found);
    if (measured)
      balance->record(
          u, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
          static_cast<double>(first[u + 1] - first[u]));
  }
  std::size_t total_pairs = 0;
  for (std::size_t t = 0; t < static_cast<std::size_t>(T); ++t) total_pairs += found_by(t).size();
  out.reserve(total_pairs);
  for (std::size_t t = 1; t < static_cast<std::size_t>(T); ++t)
    out.insert(out.end(), scratch.part[t].begin(), scratch.part[t].end());
}

// The same into a new list, with arrays of its own.
template <int Dim>
std::vector<Pair<Dim>> cell_list_pairs(const Particles<Dim>& p, double cohesion_range, double skin,
                                       int threads = 1, ThreadBalance* balance = nullptr) {
  std::vector<Pair<Dim>> out;
  CellListScratch<Dim> scratch;
  cell_list_pairs(p, cohesion_range, skin, out, scratch, threads, balance);
  return out;
}

// The oracle: every pair checked.
template <int Dim>
std::vector<Pair<Dim>> brute_force_pairs(const Particles<Dim>& p, double cohesion_range,
                                         double skin) {
  std::vector<Pair<Dim>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      if (within(p, i, j, cohesion_range, skin))
        out.push_back({static_cast<int>(i), static_cast<int>(j), Vec<Dim>::Zero()});
  return out;
}

}  // namespace hopperflow::dem
