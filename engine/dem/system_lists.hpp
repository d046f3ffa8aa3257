// System's contact lists, defined apart from the class (engine/dem/system.hpp, which includes
// this file at its end; include that one): the histories saved by particle id, the neighbour and
// wall lists rebuilt with their histories carried over, the pass over the wall contacts, and the
// pair pass and the integration on threads.
#pragma once

#include "dem/system.hpp"

namespace hopperflow::dem {

// Tangential histories by particle ids, oriented from the lower id; walls by (-1 - wall, id).
template <int Dim>
typename System<Dim>::History System<Dim>::save_history() const {
  History h;
  const Particles<Dim>& p = particles_;
  for (const Pair<Dim>& pr : pairs_) {
    if (pr.delta_t.squaredNorm() == 0.0 || pr.i >= static_cast<int>(p.size()) ||
        pr.j >= static_cast<int>(p.size()))
      continue;
    const int a = p.id[pr.i], b = p.id[pr.j];
    h[a < b ? key(a, b) : key(b, a)] = a < b ? pr.delta_t : V(-pr.delta_t);
  }
  for (std::size_t w = 0; w < wall_lists_.size(); ++w)
    for (const WallContact<Dim>& c : wall_lists_[w])
      if (c.delta_t.squaredNorm() != 0.0 && c.i < static_cast<int>(p.size()))
        h[key(-1 - static_cast<int>(w), p.id[c.i])] = c.delta_t;
  return h;
}

// The lists for the current positions. The tangential histories are carried over from
// `history` (by particle id: particles were removed, so indices moved) or, without it, from the
// lists being replaced, whose particle indices still hold: both are sorted by index, so one merge
// finds each surviving contact (the same values as through ids, with no hashing). On threads_
// threads, each over a contiguous range of pairs and of particles: the same lists at any count.
template <int Dim>
void System<Dim>::rebuild(const History* history) {
  const Particles<Dim>& p = particles_;
  // Without cohesion nothing acts beyond touching: the pair list stops there. The replaced list
  // is kept, and the new one written over the list replaced the time before (its capacity and
  // the search's arrays kept: no allocation once the bed has grown).
  std::swap(old_pairs_, pairs_);
  const std::vector<Pair<Dim>>& old = old_pairs_;
  cell_list_pairs(p, cohesive_ ? set_.cohesion_range : 0.0, set_.skin, pairs_, search_scratch_,
                  threads_, &search_balance_);
  const std::size_t T = static_cast<std::size_t>(threads_);
  old_walls_ = std::move(wall_lists_);
  std::vector<std::vector<std::vector<WallContact<Dim>>>> parts(T);
  if (T > 1) pair_cost_.resize(pairs_.size());
  auto part = [&](std::size_t t) {
    const std::size_t lo = pairs_.size() * t / T, hi = pairs_.size() * (t + 1) / T;
    carry_pair_histories(old, lo, hi, history);
    if (T > 1) cost_pairs(lo, hi);
    parts[t] = wall_lists_of(p.size() * t / T, p.size() * (t + 1) / T, history);
  };
  if (T == 1) {
    part(0);
  } else {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(T);
#pragma omp parallel for num_threads(threads_) schedule(static, 1)
    for (std::ptrdiff_t t = 0; t < n; ++t) part(static_cast<std::size_t>(t));
  }
  wall_lists_ = std::move(parts[0]);
  for (std::size_t t = 1; t < T; ++t)
    for (std::size_t w = 0; w < wall_count_; ++w)
      wall_lists_[w].insert(wall_lists_[w].end(), parts[t][w].begin(), parts[t][w].end());
  schedule_ = schedule_pairs(
      pairs_, p.size(), threads_, [&](std::size_t k) { return pair_cost_[k]; },
      pair_balance_.next_shares());
  x_at_rebuild_ = p.x;
  dirty_ = false;
  ++rebuilds_;
}

// The histories of the new pairs [lo, hi) from `history` or from the replaced list `old`.
template <int Dim>
void System<Dim>::carry_pair_histories(const std::vector<Pair<Dim>>& old, std::size_t lo,
                                       std::size_t hi, const History* history) {
  const Particles<Dim>& p = particles_;
  if (history) {
    for (std::size_t k = lo; k < hi; ++k) {
      Pair<Dim>& pr = pairs_[k];
      const int a = p.id[pr.i], b = p.id[pr.j];
      const auto it = history->find(a < b ? key(a, b) : key(b, a));
      if (it != history->end()) pr.delta_t = a < b ? it->second : V(-it->second);
    }
    return;
  }
  auto before = [](const Pair<Dim>& x, const Pair<Dim>& y) {
    return x.i < y.i || (x.i == y.i && x.j < y.j);
  };
  if (lo >= hi) return;
  auto k = static_cast<std::size_t>(std::lower_bound(old.begin(), old.end(), pairs_[lo], before) -
                                    old.begin());
  for (std::size_t q = lo; q < hi; ++q) {
    Pair<Dim>& pr = pairs_[q];
    while (k < old.size() && before(old[k], pr)) ++k;
    if (k < old.size() && old[k].i == pr.i && old[k].j == pr.j) pr.delta_t = old[k].delta_t;
  }
}

// The cost of pairs [lo, hi) in the pair pass, for the schedule: a pair within reach costs the
// whole contact law, one beyond it a distance (measured: about four times as much on the 3D
// hopper).
template <int Dim>
void System<Dim>::cost_pairs(std::size_t lo, std::size_t hi) {
  const Particles<Dim>& p = particles_;
  for (std::size_t k = lo; k < hi; ++k) {
    const Pair<Dim>& pr = pairs_[k];
    const double ri = p.radius[pr.i], rj = p.radius[pr.j];
    const double reach = pair_reach(ri, rj, cohesive_ ? set_.cohesion_range : 0.0);
    pair_cost_[k] = (p.x[pr.i] - p.x[pr.j]).squaredNorm() < reach * reach ? 4.0 : 1.0;
  }
}

template <int Dim>
typename System<Dim>::PairCounts System<Dim>::pair_counts() const {
  const Particles<Dim>& p = particles_;
  PairCounts c;
  for (const Pair<Dim>& pr : pairs_) {
    const double ri = p.radius[pr.i], rj = p.radius[pr.j];
    const double reach = pair_reach(ri, rj, cohesive_ ? set_.cohesion_range : 0.0);
    const double dist2 = (p.x[pr.i] - p.x[pr.j]).squaredNorm();
    c.within += dist2 < reach * reach ? 1 : 0;
    c.touching += dist2 < (ri + rj) * (ri + rj) ? 1 : 0;
  }
  return c;
}

// The wall lists of particles [lo, hi), in index order, with their histories from `history` or
// from the replaced lists (old_walls_).
template <int Dim>
std::vector<std::vector<WallContact<Dim>>> System<Dim>::wall_lists_of(
    std::size_t lo, std::size_t hi, const History* history) const {
  const Particles<Dim>& p = particles_;
  std::vector<std::vector<WallContact<Dim>>> lists(wall_count_);
  std::vector<std::size_t> cursor(old_walls_.size());  // in each old list: the first i >= lo
  for (std::size_t w = 0; w < old_walls_.size(); ++w)
    cursor[w] =
        static_cast<std::size_t>(std::lower_bound(old_walls_[w].begin(), old_walls_[w].end(), lo,
                                                  [](const WallContact<Dim>& c, std::size_t i) {
                                                    return static_cast<std::size_t>(c.i) < i;
                                                  }) -
                                 old_walls_[w].begin());
  // Particle i joins wall w's list, with its history.
  auto push = [&](std::size_t w, std::size_t i) {
    WallContact<Dim> c;
    c.i = static_cast<int>(i);
    if (history) {
      const auto it = history->find(key(-1 - static_cast<int>(w), p.id[i]));
      if (it != history->end()) c.delta_t = it->second;
    } else if (w < old_walls_.size()) {
      const std::vector<WallContact<Dim>>& old = old_walls_[w];
      std::size_t& k = cursor[w];
      while (k < old.size() && old[k].i < c.i) ++k;
      if (k < old.size() && old[k].i == c.i) c.delta_t = old[k].delta_t;
    }
    lists[w].push_back(c);
  };
  for (std::size_t i = lo; i < hi; ++i) {
    const double reach = p.radius[i] + set_.skin;
    const Vec2 q(p.x[i][0], p.x[i][S::up]);
    for (std::size_t k = 0; k < segments_.size(); ++k)
      if ((q - closest_point(segments_[k], q)).squaredNorm() < reach * reach)
        push(segment_index_[k], i);
    for (std::size_t k = 0; k < vibrators_.size(); ++k) {
      const double r = max_radius(vibrators_[k]) + reach;
      if ((q - vibrators_[k].centre).squaredNorm() < r * r ||
          !set_.economies.vibrator_contacts_within_reach)
        push(vibrator_index_[k], i);
    }
    if constexpr (Dim == 3)
      for (std::size_t k = 0; k < planes_.size(); ++k)
        if (planes_[k].facing * (p.x[i][1] - planes_[k].position) < reach) push(plane_index_[k], i);
  }
  return lists;
}

// One pass over every wall contact within reach. Apply = true: forces, torques, histories and
// overlap tracking (Self = System); Apply = false: records for pictures (Self = const System).
// With a clock, each kind of wall's time is added to the phase times. On more than one thread
// (Apply), each thread takes the contacts of the particles it owns in the pair pass, wall by
// wall: a particle still sums its walls in their order, and the largest overlap is merged from
// the threads' marks of each wall in the order a serial pass meets them.
// Over 80 lines: the three kinds of wall share the per-contact
// lambdas (apply or record, apart, wall motion); split, each kind would repeat them.
template <int Dim>
template <bool Apply, class Self, class Law>
// NOLINTNEXTLINE(readability-function-size): see above
void System<Dim>::wall_pass(Self& self, const std::vector<V>& v_force, Law&& law,
                            std::vector<ContactRecord<Dim>>* out, PhaseClock* clock) {
  auto lap = [&](double PhaseTimes::*phase) {
    if constexpr (Apply)
      if (clock) self.times_.*phase += clock->lap();
  };
  auto& p = self.particles_;
  // The running largest overlap / radius of a stretch of contacts, and its last update.
  struct Mark {
    double worst = 0.0, delta = 0.0, radius = 1.0;
    int i = -1;
  };
  Mark pass;  // the whole pass's
  // The wall the records of the current loop are of (records only: never split over threads).
  ContactBody body_kind = ContactBody::segment;
  int body_index = -1;
  auto handle = [&](auto& c, const ContactGeometry<Dim>& g, Mark& m) {
    const std::size_t i = static_cast<std::size_t>(c.i);
    if constexpr (Apply) {
      const ContactForce<Dim> f = law(i, g, c.delta_t);
      p.force[i] += f.total();
      p.torque[i] -= (p.radius[i] - 0.5 * g.delta) * S::torque(g.n, f.tangential);
      if (g.delta > m.worst * p.radius[i])
        m.worst = g.delta / p.radius[i], m.delta = g.delta, m.radius = p.radius[i], m.i = c.i;
    } else {
      if (g.delta <= 0.0) return;
      const ContactForce<Dim> f = law(i, g, c.delta_t);
      out->push_back(
          {V(p.x[i] - p.radius[i] * g.n), f.without_cohesion(), body_kind, c.i, body_index});
    }
  };
  // Runs body(c, mark) over a wall's contacts: in one stretch, or in the owners' stretches at
  // once, each with its own mark, merged after in list order.
  const std::size_t T = static_cast<std::size_t>(self.threads_);
  const std::vector<std::size_t>& owned = self.schedule_.first_particle;
  const bool split = Apply && T > 1 && self.schedule_current();
  // A wall's contacts are a few particles scattered over the arrays: their data is asked for
  // `ahead` contacts before it is needed (in a large bed each would otherwise be a cache miss).
  constexpr std::size_t ahead = 8;
  auto fetch = [&](std::size_t i) {
    __builtin_prefetch(&p.x[i]);
    __builtin_prefetch(&p.v[i]);
    __builtin_prefetch(&p.omega[i]);
    __builtin_prefetch(&v_force[i]);
    __builtin_prefetch(&p.radius[i]);
    __builtin_prefetch(&p.force[i], 1);
    __builtin_prefetch(&p.torque[i], 1);
  };
  // Contacts [lo, hi) of a list, into mark m.
  auto walk = [&](auto& list, std::size_t lo, std::size_t hi, auto& body, Mark& m) {
    for (std::size_t k = lo; k < hi; ++k) {
      if (k + ahead < hi) fetch(static_cast<std::size_t>(list[k + ahead].i));
      body(list[k], m);
    }
  };
  auto over = [&](auto& list, auto&& body) {
    if (!split) {
      walk(list, 0, list.size(), body, pass);
      return;
    }
    std::vector<Mark> marks(T);
    const std::ptrdiff_t parts = static_cast<std::ptrdiff_t>(T);
#pragma omp parallel for num_threads(self.threads_) schedule(static, 1)
    for (std::ptrdiff_t k = 0; k < parts; ++k) {
      const std::size_t t = static_cast<std::size_t>(k);
      auto first_of = [&](std::size_t particle) {
        return static_cast<std::size_t>(std::lower_bound(list.begin(), list.end(), particle,
                                                         [](const auto& c, std::size_t q) {
                                                           return static_cast<std::size_t>(c.i) < q;
                                                         }) -
                                        list.begin());
      };
      walk(list, first_of(owned[t]), first_of(owned[t + 1]), body, marks[t]);
    }
    for (const Mark& m : marks)
      if (m.i >= 0 && m.delta > pass.worst * m.radius)
        pass.worst = m.delta / m.radius, pass.delta = m.delta, pass.radius = m.radius, pass.i = m.i;
  };
  auto apart = [&](auto& c) {
    if constexpr (Apply) c.delta_t.setZero();
  };
  // The particle's surface velocity at the middle of the overlap over the last step, and its
  // normal velocity at the force time, against a wall whose surface moves at u.
  auto wall_motion = [&](std::size_t i, ContactGeometry<Dim>& g, const V& u) {
    g.v_rel = p.v[i] - S::cross(p.omega[i], (p.radius[i] - 0.5 * g.delta) * g.n) - u;
    g.v_n = (v_force[i] - u).dot(g.n);
  };
  for (std::size_t s = 0; s < self.segments_.size(); ++s) {
    const bool exists = self.time < self.segment_until_[s];
    body_kind = ContactBody::segment;
    body_index = static_cast<int>(s);
    over(self.wall_lists_[self.segment_index_[s]], [&](auto& c, Mark& m) {
      const std::size_t i = static_cast<std::size_t>(c.i);
      const Vec2 q(p.x[i][0], p.x[i][S::up]);
      const Vec2 d = q - closest_point(self.segments_[s], q);
      const double dist2 = d.squaredNorm();
      if (!exists || dist2 >= p.radius[i] * p.radius[i] || dist2 == 0.0) {
        apart(c);
        return;
      }
      const double dist = std::sqrt(dist2);
      ContactGeometry<Dim> g;
      g.n = lift(d / dist);
      g.delta = p.radius[i] - dist;
      g.r_c = 0.0;
      wall_motion(i, g, V::Zero());
      handle(c, g, m);
    });
  }
  lap(&PhaseTimes::segments);
  for (std::size_t k = 0; k < self.vibrators_.size(); ++k) {
    const Vibrator& v = self.vibrators_[k];
    const VibratorBody body(v, radius(v, self.time));
    // The surface moves along its normal only: dr/dt on the arc, at rest on the flat faces
    // (VibratorBody::surface_velocity).
    const double rdot = radial_velocity(v, self.time);
    body_kind = ContactBody::vibrator;
    body_index = static_cast<int>(k);
    over(self.wall_lists_[self.vibrator_index_[k]], [&](auto& c, Mark& m) {
      const std::size_t i = static_cast<std::size_t>(c.i);
      const Vec2 q(p.x[i][0], p.x[i][S::up]);
      const BodyDistance b = body.distance(q);
      if (!(b.distance < p.radius[i])) {  // also apart for an empty body (infinite distance)
        apart(c);
        return;
      }
      ContactGeometry<Dim> g;
      g.n = lift(b.normal);
      g.delta = p.radius[i] - b.distance;
      g.r_c = 0.0;
      wall_motion(i, g, lift(body.surface_velocity(b, rdot)));
      handle(c, g, m);
    });
  }
  lap(&PhaseTimes::vibrators);
  if constexpr (Dim == 3)
    for (std::size_t k = 0; k < self.planes_.size(); ++k) {
      const PlaneWallY& pl = self.planes_[k];
      body_kind = ContactBody::plane;
      body_index = static_cast<int>(k);
      over(self.wall_lists_[self.plane_index_[k]], [&](auto& c, Mark& m) {
        const std::size_t i = static_cast<std::size_t>(c.i);
        const double gap = pl.facing * (p.x[i][1] - pl.position);
        if (gap >= p.radius[i]) {
          apart(c);
          return;
        }
        ContactGeometry<Dim> g;
        g.n = V(0.0, pl.facing, 0.0);
        g.delta = p.radius[i] - gap;
        g.r_c = 0.0;
        wall_motion(i, g, V::Zero());
        handle(c, g, m);
      });
    }
  lap(&PhaseTimes::planes);
  if constexpr (Apply) self.note_overlap(pass.worst, pass.i);
}

// The production pair pass (System::pair_forces).
template <int Dim>
void System<Dim>::pair_forces(double dt) {
  Particles<Dim>& p = particles_;
  const int T = schedule_.threads;
  cross_push_.resize(schedule_.cross.size());
  marks_.assign(static_cast<std::size_t>(T), {});
  const PairArrays<Dim> arrays{p.x.data(),     p.radius.data(), p.v.data(),     v_force_.data(),
                               p.omega.data(), p.force.data(),  p.torque.data()};
  const PairPass<Dim> pass{
      set_.particle_law, set_.cohesion_range, dt,         arrays,
      pairs_.data(),     cross_push_.data(),  &schedule_, pair_kernel() == PairKernel::lanes};
  auto part = [&](int t, bool cross) {
    const std::size_t u = static_cast<std::size_t>(t);
    if (cross)
      cohesive_ ? pair_pass_cross<true>(pass, u, marks_[u])
                : pair_pass_cross<false>(pass, u, marks_[u]);
    else
      cohesive_ ? pair_pass_own<true>(pass, u, marks_[u])
                : pair_pass_own<false>(pass, u, marks_[u]);
  };
  if (T == 1) {
    part(0, false);
  } else {
    using Clock = std::chrono::steady_clock;
    auto seconds = [](Clock::time_point start) {
      return std::chrono::duration<double>(Clock::now() - start).count();
    };
    std::vector<double> busy(static_cast<std::size_t>(T), 0.0);
#pragma omp parallel num_threads(T)
    {
#pragma omp for schedule(static, 1)
      for (int t = 0; t < T; ++t) {
        const auto start = Clock::now();
        part(t, true);
        busy[static_cast<std::size_t>(t)] = seconds(start);
      }
#pragma omp for schedule(static, 1)
      for (int t = 0; t < T; ++t) {
        const auto start = Clock::now();
        part(t, false);
        const std::size_t u = static_cast<std::size_t>(t);
        pair_balance_.record(u, busy[u] + seconds(start), schedule_.weight[u]);
      }
    }
  }
  OverlapMark worst;
  for (const OverlapMark& m : marks_) worst.merge(m);
  note_overlap(worst.ratio, worst.index);
}

// Advances velocities and positions by dt (System::integrate).
template <int Dim>
void System<Dim>::integrate(double dt) {
  Particles<Dim>& p = particles_;
  std::vector<int>& beyond = moved_by_range_;
  beyond.assign(static_cast<std::size_t>(threads_), 0);
  for_particle_ranges([&](std::size_t lo, std::size_t hi, std::size_t t) {
    // The arrays as locals: the stores cannot alias them, so the loop does not reload them.
    V* const x = p.x.data();
    V* const v = p.v.data();
    auto* const omega = p.omega.data();
    const V* const force = p.force.data();
    const auto* const torque = p.torque.data();
    const double* const inv_mass = p.inv_mass.data();
    const double* const inv_inertia = p.inv_inertia.data();
    const V* const x_built = x_at_rebuild_.data();
    // Locals, not captured references, which a store to a double could alias.
    V g = V::Zero();
    g[S::up] = -set_.g;
    const double step = dt, within2 = 0.25 * set_.skin * set_.skin;
    int any = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      v[i] += (force[i] * inv_mass[i] + g) * step;
      omega[i] += torque[i] * (inv_inertia[i] * step);
      x[i] += v[i] * step;
      // Not within half the skin of where the lists were built (beyond it, or not finite).
      any |= !((x[i] - x_built[i]).squaredNorm() <= within2) ? 1 : 0;
    }
    beyond[t] = any;
  });
  const bool moved = std::any_of(beyond.begin(), beyond.end(), [](int b) { return b != 0; });
  std::size_t bad = p.size();  // the first particle with a non-finite position
  if (moved)                   // rarely: only on the steps that trigger a rebuild
    for (std::size_t i = 0; i < p.size() && bad == p.size(); ++i)
      if (!std::isfinite((p.x[i] - x_at_rebuild_[i]).squaredNorm())) bad = i;
  if (moved) dirty_ = true;
  if (bad < p.size() && !instability_.found)
    instability_ = {true, time + dt, p.id[bad], std::numeric_limits<double>::quiet_NaN(),
                    "non-finite position"};
}

}  // namespace hopperflow::dem
