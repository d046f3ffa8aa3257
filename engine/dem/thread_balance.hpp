// How a phase that runs in ranges, one per thread, shares its work: in proportion to the speed
// each thread has shown (work per second) since the last split, so that the threads end together
// even when one core is slower than the other (a cache it shares with a busy neighbour, data
// that lives in the other core's cache). Only the time depends on it: the phases that use it
// (the pair pass and the cell-list search) give the same results for any split.
#pragma once

#include <cstddef>
#include <numeric>
#include <vector>

namespace hopperflow::dem {

class ThreadBalance {
 public:
  explicit ThreadBalance(int threads = 1) { reset(threads); }

  void reset(int threads) {
    const std::size_t T = static_cast<std::size_t>(threads < 1 ? 1 : threads);
    shares_.assign(T, 1.0 / static_cast<double>(T));
    seconds_.assign(T, 0.0);
    work_.assign(T, 0.0);
  }

  // Thread t spent `seconds` on `work` units (called by thread t only).
  void record(std::size_t t, double seconds, double work) {
    seconds_[t] += seconds;
    work_[t] += work;
  }

  // The share of the work for each thread in the next split (summing to 1): half the old share,
  // half the speeds measured since the last call; unchanged until every thread has a measure.
  const std::vector<double>& next_shares() {
    std::vector<double> speed(shares_.size());
    for (std::size_t t = 0; t < shares_.size(); ++t) {
      if (!(seconds_[t] > 0.0 && work_[t] > 0.0)) return shares_;
      speed[t] = work_[t] / seconds_[t];
    }
    const double total = std::accumulate(speed.begin(), speed.end(), 0.0);
    for (std::size_t t = 0; t < shares_.size(); ++t) {
      shares_[t] = 0.5 * shares_[t] + 0.5 * speed[t] / total;
      seconds_[t] = work_[t] = 0.0;
    }
    return shares_;
  }

  const std::vector<double>& shares() const { return shares_; }

 private:
  std::vector<double> shares_, seconds_, work_;
};

}  // namespace hopperflow::dem
