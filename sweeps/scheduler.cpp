#include "sweeps/scheduler.hpp"

#include <omp.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "dem/hopper.hpp"
#include "sweeps/cell_search.hpp"

namespace hopperflow::sweeps {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The filled, settled state of one replicate of a cell at t_vib, shared by its frequencies.
struct Checkpoint {
  std::unique_ptr<dem::HopperRun<2>> two;
  std::unique_ptr<dem::HopperRun<3>> three;
  double seconds = 0.0;  // wall time of the fill, as its runs' wall_seconds count it
  int uses = 0;
};

// One cell in progress: its search and the settled states of its replicates.
// Its settled states live until the cell settles: at most (threads + 1) cells x the replicates
// they have used are held at once (a few MB each in 3D).
struct CellWork {
  CellWork(const SweepSpec& spec, const Cell& c) : cell(&c), search(spec, c) {}
  const Cell* cell = nullptr;
  CellSearch search;
  int outstanding = 0;                    // tasks of the current round still running
  std::map<int, Checkpoint> checkpoints;  // by replicate
};

// The runs of one replicate of a cell in the current round: one thread does them in order, so
// a settled state is never used by two threads at once.
struct Task {
  CellWork* work = nullptr;
  int replicate = 0;
  std::vector<double> frequencies;  // Hz
};

class Scheduler {
 public:
  Scheduler(const SweepSpec& spec, const std::vector<Cell>& cells, Store& store,
            const SweepOptions& options, const std::atomic<int>& stop)
      : spec_(spec), store_(store), options_(options), stop_(stop) {
    std::map<int, bool> done;
    for (const StoredCell& c : store.cells()) done[c.cell] = c.done;
    for (const Cell& c : cells)
      if (!done[c.index]) pending_.push_back(&c);
    summary_.cells_total = static_cast<int>(cells.size());
    summary_.cells_done = summary_.cells_total - static_cast<int>(pending_.size());
    runs_estimated_ = static_cast<int>(pending_.size()) * runs_per_cell();
  }

  SweepSummary run() {
    const auto start = Clock::now();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      activate();
    }
#pragma omp parallel num_threads(std::max(1, options_.threads))
    worker();
    if (failure_) std::rethrow_exception(failure_);
    SweepSummary s = summary_;
    s.interrupted = s.cells_done < s.cells_total;
    s.seconds = seconds_since(start);
    return s;
  }

 private:
  int runs_per_cell() const {
    return sweeps::runs_per_cell(spec_);
  }

  bool stopping() const {
    return stop_.load() != 0 || failed_.load();
  }

  // Keeps enough cells in progress (under the lock) that a thread never waits for a round of
  // another cell to end: one more than the threads.
  void activate() {
    const std::size_t target = static_cast<std::size_t>(std::max(2, options_.threads + 1));
    while (active_.size() < target && !pending_.empty() && !stopping()) {
      auto work = std::make_unique<CellWork>(spec_, *pending_.front());
      pending_.pop_front();
      CellWork* w = work.get();
      active_.push_back(std::move(work));
      advance(*w);
    }
  }

  std::uint64_t seed_of(const CellWork& w, int replicate) const {
    return w.cell->scene.seed + static_cast<std::uint64_t>(replicate);
  }

  // The next round of a cell: requests already in the database are answered from it, the others
  // become tasks; a cell with nothing left to ask is settled. Under the lock.
  void advance(CellWork& w) {
    for (;;) {
      const std::vector<RunRequest> requests = w.search.next();
      if (requests.empty()) {
        settle(w);
        return;
      }
      std::map<int, Task> tasks;  // by replicate
      for (const RunRequest& r : requests) {
        if (const auto stored = store_.find_run(w.cell->index, r.f, seed_of(w, r.replicate))) {
          ++summary_.runs_reused;
          w.search.add(r, stored->fraction, stored->t90, stored->status != dem::RunStatus::ok,
                       store_.curve(stored->run_id));
          continue;
        }
        Task& t = tasks[r.replicate];
        t.work = &w;
        t.replicate = r.replicate;
        t.frequencies.push_back(r.f);
      }
      if (tasks.empty()) continue;  // the whole round was stored: ask for the next
      w.outstanding = static_cast<int>(tasks.size());
      for (auto& [r, t] : tasks) queue_.push_back(std::move(t));
      ready_.notify_all();
      return;
    }
  }

  void settle(CellWork& w) {
    const int requested = w.search.settle(store_);  // runs the cell asked for, stored or new
    for (const auto& [r, c] : w.checkpoints) {
      if (c.uses > 0) summary_.shared_seconds += c.seconds;
      if (c.uses > 1) summary_.saved_seconds += (c.uses - 1) * c.seconds;
    }
    runs_estimated_ -= runs_per_cell() - requested;
    ++summary_.cells_done;
    progress();
    for (auto it = active_.begin(); it != active_.end(); ++it)
      if (it->get() == &w) {
        active_.erase(it);  // w is gone from here on
        break;
      }
    ready_.notify_all();
  }

  void progress() {
    if (options_.on_progress)
      options_.on_progress(runs_done_, runs_estimated_, summary_.cells_done, summary_.cells_total);
  }

  template <int Dim>
  static std::unique_ptr<dem::HopperRun<Dim>>& slot(Checkpoint& c) {
    if constexpr (Dim == 2)
      return c.two;
    else
      return c.three;
  }

  // One run of a task, outside the lock.
  template <int Dim>
  dem::RunResult simulate(Task& t, double f) {
    const dem::Scene& scene = t.work->cell->scene;
    if (spec_.mode != Mode::fcrit) {  // every replicate its own fill, at the cell's frequency
      dem::Scene s = scene;
      s.seed = seed_of(*t.work, t.replicate);
      dem::HopperRun<Dim> run(s);
      run.advance_to(scene.t_end);
      return run.result();
    }
    Checkpoint* c = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      c = &t.work->checkpoints[t.replicate];  // map nodes stay put; this task alone uses it
    }
    auto& state = slot<Dim>(*c);
    const bool made = !state;
    if (made) {
      dem::Scene s = scene;
      s.f = 0.0;
      s.seed = seed_of(*t.work, t.replicate);
      state = std::make_unique<dem::HopperRun<Dim>>(s);
      state->advance_to(std::min(s.t_vib, s.t_end));
      c->seconds = state->wall_seconds();
    }
    ++c->uses;
    dem::HopperRun<Dim> run = *state;  // the filled, settled state at t_vib
    run.set_frequency(f);
    if (options_.early_stop_margin > 0.0)
      run.set_early_stop(t.work->search.early_stop(options_.early_stop_margin));
    run.advance_to(scene.t_end);
    dem::RunResult r = run.result();
    r.shared_fill_seconds = c->seconds;
    r.made_shared_fill = made;
    return r;
  }

  void execute(Task& t) {
    CellWork& w = *t.work;
    for (const double f : t.frequencies) {
      if (stopping()) break;
      const dem::RunResult r = w.cell->scene.dim == 3 ? simulate<3>(t, f) : simulate<2>(t, f);
      nlohmann::json params = w.cell->params;
      params["f"] = f;
      const std::uint64_t seed = seed_of(w, t.replicate);
      std::lock_guard<std::mutex> lock(mutex_);
      store_.add_run(w.cell->index, f, seed, params, r,
                     classify(r.discharged_fraction, spec_.thresholds), options_.code_version);
      w.search.add({f, t.replicate}, r.discharged_fraction, r.t90, r.status != dem::RunStatus::ok,
                   r.curve);
      ++summary_.runs_new;
      if (r.stopped_early) {
        ++summary_.runs_stopped_early;
        summary_.early_stop_seconds += w.cell->scene.t_end - r.t_stop;
      }
      ++runs_done_;
      progress();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (--w.outstanding == 0 && !stopping()) {
      advance(w);
      activate();
    }
    ready_.notify_all();
  }

  void worker() {
    for (;;) {
      Task task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return stopping() || !queue_.empty() || active_.empty(); });
        if (stopping() || queue_.empty()) return;  // stopped, or every cell settled
        task = std::move(queue_.front());
        queue_.pop_front();
      }
      try {
        execute(task);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!failure_) failure_ = std::current_exception();
        failed_ = true;
        ready_.notify_all();
      }
    }
  }

  const SweepSpec& spec_;
  Store& store_;
  const SweepOptions& options_;
  const std::atomic<int>& stop_;
  std::mutex mutex_;  // guards everything below and the store
  std::condition_variable ready_;
  std::deque<const Cell*> pending_;
  std::vector<std::unique_ptr<CellWork>> active_;
  std::deque<Task> queue_;
  std::exception_ptr failure_;
  std::atomic<bool> failed_{false};
  int runs_done_ = 0, runs_estimated_ = 0;
  SweepSummary summary_;
};

}  // namespace

SweepSummary run_sweep(const SweepSpec& spec, const std::vector<Cell>& cells, Store& store,
                       const SweepOptions& options, const std::atomic<int>& stop) {
  Scheduler scheduler(spec, cells, store, options, stop);
  return scheduler.run();
}

}  // namespace hopperflow::sweeps
