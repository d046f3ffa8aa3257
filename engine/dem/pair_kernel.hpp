// The particle-particle pass of a step (the production kernel, in double precision): every
// pair of the Verlet list through the contact law, its forces and torques summed per particle,
// on one thread or several with the same result to the bit.
//
// Each particle's sum takes its pairs' contributions in pair-list order, as a serial pass would:
// the threads own consecutive particles and the pairs whose first particle they own (the list is
// sorted by it); a pair whose second particle belongs to a later thread (a "cross" pair, few when
// the particle order is spatial) is computed first and its result kept, so that its later thread
// adds it before its own pairs, where a serial pass would have added it. The arithmetic is System's
// contact geometry and contact_force, operation for operation.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/pair_lanes.hpp"
#include "dem/vec.hpp"

namespace hopperflow::dem {

// The largest overlap / smaller radius of a pass, the first pair (list index) that has it and
// its first particle (index). The same whatever order the pairs are visited in.
struct OverlapMark {
  double ratio = 0.0;
  std::size_t pair = 0;
  int index = -1;
  void offer(double delta, double r_min, std::size_t k, int i) {
    // Divides only for a candidate within 1e-9 of the mark (rarely), so ties are decided exactly.
    if (!(delta > (1.0 - 1e-9) * ratio * r_min)) return;
    const double q = delta / r_min;
    if (q > ratio || (q == ratio && index >= 0 && k < pair)) *this = {q, k, i};
  }
  void merge(const OverlapMark& o) {
    if (o.index >= 0 && (o.ratio > ratio || (o.ratio == ratio && (index < 0 || o.pair < pair))))
      *this = o;
  }
};

// What one pair adds: nothing (beyond reach), a force only (apart, within the cohesion range), or
// a force and the two torques (touching).
template <int Dim>
struct PairPush {
  enum Kind : int { none, force_only, full };
  Kind kind = none;
  Vec<Dim> total;
  typename Space<Dim>::Spin torque_i, torque_j;
  void add_to_i(Vec<Dim>& force, typename Space<Dim>::Spin& torque) const {
    if (kind != none) force += total;
    if (kind == full) torque -= torque_i;
  }
  void add_to_j(Vec<Dim>& force, typename Space<Dim>::Spin& torque) const {
    if (kind != none) force -= total;
    if (kind == full) torque -= torque_j;
  }
};

// The particle arrays a pass reads and the sums it writes (Particles' arrays, by pointer).
template <int Dim>
struct PairArrays {
  const Vec<Dim>* x = nullptr;
  const double* radius = nullptr;
  const Vec<Dim>* v = nullptr;        // half-step velocity
  const Vec<Dim>* v_force = nullptr;  // velocity predicted at the force time (the dashpot's)
  const typename Space<Dim>::Spin* omega = nullptr;
  Vec<Dim>* force = nullptr;
  typename Space<Dim>::Spin* torque = nullptr;
};

// The start of a pair's law: its separation, radii and cohesion range, and whether it is within
// reach (touching, or apart within the cohesion range; not at one point). The one reach test of
// both kernels, so that the lanes' pick (pick_within_reach) decides as the scalar kernel does.
template <int Dim>
struct PairReach {
  Vec<Dim> d;
  double ri, rj, r_c, dist2;
  bool within;
};
template <bool Cohesive, int Dim>
[[gnu::always_inline]] inline PairReach<Dim> pair_reach_of(double cohesion_range,
                                                           const PairArrays<Dim>& a, std::size_t i,
                                                           std::size_t j) {
  PairReach<Dim> r;
  r.d = a.x[i] - a.x[j];
  r.ri = a.radius[i];
  r.rj = a.radius[j];
  r.r_c = cohesion_range * 0.5 * (r.ri + r.rj);
  const double reach = r.ri + r.rj + (Cohesive ? r.r_c : 0.0);
  r.dist2 = r.d.squaredNorm();
  r.within = !(r.dist2 >= reach * reach || r.dist2 == 0.0);
  return r;
}

// One pair's contribution, handed to sink(kind, total, torque_i, torque_j) (a serial pass adds
// it at once, a cross pair keeps it); updates its history. Returns its overlap when touching,
// else 0.
template <bool Cohesive, int Dim, class Sink>
[[gnu::always_inline]] inline double pair_contact(const ContactLaw& law, double cohesion_range,
                                                  double dt, const PairArrays<Dim>& a,
                                                  Pair<Dim>& pr, Sink&& sink) {
  using V = Vec<Dim>;
  using S = Space<Dim>;
  using Push = PairPush<Dim>;
  const std::size_t i = static_cast<std::size_t>(pr.i), j = static_cast<std::size_t>(pr.j);
  const PairReach<Dim> r = pair_reach_of<Cohesive>(cohesion_range, a, i, j);
  if (!r.within) {
    pr.delta_t.setZero();
    return 0.0;
  }
  const V& d = r.d;
  const double ri = r.ri, rj = r.rj, r_c = r.r_c, dist2 = r.dist2;
  const double dist = std::sqrt(dist2);
  ContactGeometry<Dim> g;
  g.n = d * (1.0 / dist);
  g.delta = ri + rj - dist;
  g.r_c = r_c;
  if (g.delta <= 0.0) {  // apart: the attraction alone, along -n; no torque; history erased
    pr.delta_t.setZero();
    if constexpr (Cohesive)
      sink(Push::force_only, V((0.0 - cohesive_force(law, g.delta, g.r_c)) * g.n), S::zero_spin(),
           S::zero_spin());
    return 0.0;
  }
  const double arm_i = ri - 0.5 * g.delta;
  const double arm_j = rj - 0.5 * g.delta;
  // v_i - v_j + omega_i x (-arm_i n) - omega_j x (arm_j n), with one cross product.
  g.v_rel = a.v[i] - a.v[j] - S::cross(arm_i * a.omega[i] + arm_j * a.omega[j], g.n);
  g.v_n = (a.v_force[i] - a.v_force[j]).dot(g.n);
  const ContactForce<Dim> f = contact_force<Cohesive>(law, g, dt, pr.delta_t);
  const auto t = S::torque(g.n, f.tangential);  // n x F_t
  sink(Push::full, f.total(), arm_i * t, arm_j * t);
  return g.delta;
}

// How the pairs are shared among `threads` threads; rebuilt with the pair list.
struct PairSchedule {
  int threads = 1;
  std::vector<std::size_t> first_particle;  // thread t owns particles [first_particle[t], [t+1])
  std::vector<std::size_t> first_pair;      // and pairs [first_pair[t], [t+1])
  std::vector<std::size_t> cross;           // pairs reaching a later thread, by thread, in order
  std::vector<std::size_t> first_cross;     // thread t's are cross[first_cross[t] .. [t+1])
  std::vector<std::size_t> incoming;        // cross slots by second particle, in pair order
  std::vector<std::size_t> first_incoming;  // particle k's are incoming[first_incoming[k]..[k+1])
  std::vector<double> weight;               // of each thread's pairs (more than one thread)
};

// Shares the pairs (sorted by first particle) of n particles among `threads`, each thread about
// the same total of weight(k) (the cost of pair k, > 0), so that the threads end together. How
// they are shared changes no result, only the time.
// `shares` (one per thread, summing to 1; empty: equal) gives thread t that share of the total.
template <int Dim, class Weight>
PairSchedule schedule_pairs(const std::vector<Pair<Dim>>& pairs, std::size_t n, int threads,
                            Weight&& weight, const std::vector<double>& shares = {}) {
  PairSchedule s;
  s.threads = std::max(1, threads);
  const std::size_t T = static_cast<std::size_t>(s.threads);
  s.first_particle.assign(T + 1, n);
  s.first_pair.assign(T + 1, pairs.size());
  s.first_particle[0] = 0;
  s.first_pair[0] = 0;
  std::vector<double> cumulative;  // weight of the pairs before k
  if (T > 1) {
    cumulative.resize(pairs.size() + 1, 0.0);
    for (std::size_t q = 0; q < pairs.size(); ++q) cumulative[q + 1] = cumulative[q] + weight(q);
  }
  std::size_t k = 0;    // pair cursor
  double before = 0.0;  // the shares of the threads before t
  for (std::size_t t = 1; t < T; ++t) {
    before += shares.size() == T ? shares[t - 1] : 1.0 / static_cast<double>(T);
    const double target = cumulative.back() * before;
    k = std::max(k, static_cast<std::size_t>(
                        std::lower_bound(cumulative.begin(), cumulative.end() - 1, target) -
                        cumulative.begin()));
    // Move to the first pair of a particle, so that each particle's pairs stay in one thread.
    while (k < pairs.size() && k > 0 && pairs[k].i == pairs[k - 1].i) ++k;
    s.first_pair[t] = k;
    s.first_particle[t] = k < pairs.size() ? static_cast<std::size_t>(pairs[k].i) : n;
    s.first_particle[t] = std::max(s.first_particle[t], s.first_particle[t - 1]);
  }
  s.weight.assign(T, 0.0);
  if (T > 1)
    for (std::size_t t = 0; t < T; ++t)
      s.weight[t] = cumulative[s.first_pair[t + 1]] - cumulative[s.first_pair[t]];
  s.first_cross.assign(T + 1, 0);
  for (std::size_t t = 0; t < T; ++t) {
    s.first_cross[t] = s.cross.size();
    for (std::size_t p = s.first_pair[t]; p < s.first_pair[t + 1]; ++p)
      if (static_cast<std::size_t>(pairs[p].j) >= s.first_particle[t + 1]) s.cross.push_back(p);
  }
  s.first_cross[T] = s.cross.size();
  s.first_incoming.assign(n + 1, 0);
  for (std::size_t c = 0; c < s.cross.size(); ++c)
    ++s.first_incoming[static_cast<std::size_t>(pairs[s.cross[c]].j) + 1];
  for (std::size_t q = 0; q < n; ++q) s.first_incoming[q + 1] += s.first_incoming[q];
  s.incoming.resize(s.cross.size());
  std::vector<std::size_t> fill(s.first_incoming.begin(), s.first_incoming.end() - 1);
  for (std::size_t c = 0; c < s.cross.size(); ++c)
    s.incoming[fill[static_cast<std::size_t>(pairs[s.cross[c]].j)]++] = c;
  return s;
}

// The same, every pair of one weight.
template <int Dim>
PairSchedule schedule_pairs(const std::vector<Pair<Dim>>& pairs, std::size_t n, int threads) {
  return schedule_pairs(pairs, n, threads, [](std::size_t) { return 1.0; });
}

// The shared state of one pass.
template <int Dim>
struct PairPass {
  ContactLaw law;
  double cohesion_range = 0.0;
  double dt = 0.0;
  PairArrays<Dim> arrays;
  Pair<Dim>* pairs = nullptr;
  PairPush<Dim>* cross_push = nullptr;  // one per cross pair
  const PairSchedule* schedule = nullptr;
  bool lanes = false;  // the law eight pairs at a time in AVX-512 lanes (pair_lanes.hpp)
};

static_assert(
    sizeof(Pair<3>) == 32 && sizeof(Pair<2>) == 32 && offsetof(Pair<3>, delta_t) == 8 &&
        offsetof(Pair<2>, delta_t) == 16,
    "pair_lanes.cpp reads Pair records 32 bytes apart, the history in their last doubles");
static_assert(sizeof(Vec<3>) == 24 && sizeof(Vec<2>) == 16,
              "pair_lanes.cpp reads the particle arrays as doubles");

// Lane l of a lanes' result: a vector from its first Dim rows, a spin (a 3-vector, or a 2D
// omega_y) from its rows as Space<Dim> holds it.
template <int Dim>
Vec<Dim> lane_vec(const double (&rows)[3][kPairLanes], std::uint32_t l) {
  if constexpr (Dim == 3)
    return Vec<3>(rows[0][l], rows[1][l], rows[2][l]);
  else
    return Vec<2>(rows[0][l], rows[1][l]);
}
template <int Dim>
typename Space<Dim>::Spin lane_spin(const double (&rows)[3][kPairLanes], std::uint32_t l) {
  if constexpr (Dim == 3)
    return lane_vec<3>(rows, l);
  else
    return rows[0][l];
}

// The pairs [first, first + count) within reach, by list index in list order, into `within`
// (room for count); returns how many. The histories of those beyond reach are erased, as the
// scalar kernel erases them. In scalar code: the lanes' own pick cost more (its gathers and
// compressed stores), the more so in a bed larger than the caches (docs/performance.md, "The
// dearer pair is the footprint").
template <bool Cohesive, int Dim>
std::uint32_t pick_within_reach(double cohesion_range, const PairArrays<Dim>& a, Pair<Dim>* pairs,
                                std::size_t first, std::uint32_t count, std::uint32_t* within) {
  std::uint32_t n = 0;
  for (std::uint32_t e = 0; e < count; ++e) {
    Pair<Dim>& pr = pairs[first + e];
    const bool in = pair_reach_of<Cohesive>(cohesion_range, a, static_cast<std::size_t>(pr.i),
                                            static_cast<std::size_t>(pr.j))
                        .within;
    within[n] = static_cast<std::uint32_t>(first + e);
    n += in ? 1 : 0;
    if (!in) pr.delta_t.setZero();
  }
  return n;
}

// The own pairs [k, stop) through the lanes: those within reach picked out in list order, then
// the law on them eight at a time, their results added in list order as the scalar pass adds them
// (pair_pass_own's sink); a pair beyond reach adds nothing in either.
template <bool Cohesive, int Dim>
void pair_lanes_own(const PairLaneInput& in, double range, const PairArrays<Dim>& a,
                    Pair<Dim>* pairs, std::size_t k, std::size_t stop, OverlapMark& worst) {
  constexpr std::uint32_t kChunk = 256;
  std::uint32_t within[kChunk + kPairLanes] = {};
  PairLaneOutput out;
  for (; k < stop; k += kChunk) {
    const auto count = static_cast<std::uint32_t>(std::min<std::size_t>(kChunk, stop - k));
    const std::uint32_t n = pick_within_reach<Cohesive, Dim>(range, a, pairs, k, count, within);
    for (std::uint32_t b = 0; b < n; b += kPairLanes) {
      const std::uint32_t lanes = std::min<std::uint32_t>(kPairLanes, n - b);
      pair_lanes<Cohesive, Dim>(in, pairs, within + b, lanes, out);
      for (std::uint32_t l = 0; l < lanes; ++l) {
        Pair<Dim>& pr = pairs[within[b + l]];
        pr.delta_t = lane_vec<Dim>(out.history, l);
        const bool touching = (out.touching & (1u << l)) != 0;
        if (!Cohesive && !touching) continue;
        const std::size_t i = static_cast<std::size_t>(pr.i), j = static_cast<std::size_t>(pr.j);
        const Vec<Dim> total = lane_vec<Dim>(out.total, l);
        a.force[i] += total;
        a.force[j] -= total;
        if (!touching) continue;
        a.torque[i] -= lane_spin<Dim>(out.torque_i, l);
        a.torque[j] -= lane_spin<Dim>(out.torque_j, l);
        worst.offer(out.delta[l], std::min(a.radius[i], a.radius[j]), within[b + l], pr.i);
      }
    }
  }
}

// Thread t's first part: its cross pairs, kept for the threads that own their second particle.
template <bool Cohesive, int Dim>
void pair_pass_cross(const PairPass<Dim>& pass, std::size_t t, OverlapMark& worst) {
  const ContactLaw law = pass.law;  // a local the stores cannot alias
  const PairSchedule& s = *pass.schedule;
  const PairArrays<Dim>& a = pass.arrays;
  for (std::size_t c = s.first_cross[t]; c < s.first_cross[t + 1]; ++c) {
    const std::size_t k = s.cross[c];
    Pair<Dim>& pr = pass.pairs[k];
    PairPush<Dim>& keep = pass.cross_push[c];
    keep.kind = PairPush<Dim>::none;
    const double delta =
        pair_contact<Cohesive>(law, pass.cohesion_range, pass.dt, a, pr,
                               [&](auto kind, const auto& f, const auto& ti, const auto& tj) {
                                 keep.kind = kind;
                                 keep.total = f;
                                 keep.torque_i = ti;
                                 keep.torque_j = tj;
                               });
    if (delta > 0.0) worst.offer(delta, std::min(a.radius[pr.i], a.radius[pr.j]), k, pr.i);
  }
}

// Thread t's second part: its particles' sums, from the earlier threads' cross pairs that reach
// them, then from its own pairs in order.
template <bool Cohesive, int Dim>
void pair_pass_own(const PairPass<Dim>& pass, std::size_t t, OverlapMark& worst) {
  using Push = PairPush<Dim>;
  const ContactLaw law = pass.law;
  const double range = pass.cohesion_range, dt = pass.dt;
  const PairSchedule& s = *pass.schedule;
  const PairArrays<Dim>& a = pass.arrays;
  Vec<Dim>* force = a.force;
  auto* torque = a.torque;
  for (std::size_t q = s.first_particle[t]; q < s.first_particle[t + 1]; ++q) {
    force[q].setZero();
    torque[q] = Space<Dim>::zero_spin();
    for (std::size_t m = s.first_incoming[q]; m < s.first_incoming[q + 1]; ++m)
      pass.cross_push[s.incoming[m]].add_to_j(force[q], torque[q]);
  }
  // The own pairs between two cross pairs in one tight loop, then the cross pair's kept result.
  const PairLaneInput in = {reinterpret_cast<const double*>(a.x),
                            a.radius,
                            reinterpret_cast<const double*>(a.v),
                            reinterpret_cast<const double*>(a.v_force),
                            reinterpret_cast<const double*>(a.omega),
                            law.k_n,
                            law.k_na,
                            law.c_n,
                            law.k_t,
                            law.mu,
                            range * 0.5,
                            dt};
  std::size_t k = s.first_pair[t];
  for (std::size_t c = s.first_cross[t]; c <= s.first_cross[t + 1]; ++c) {
    const std::size_t stop = c < s.first_cross[t + 1] ? s.cross[c] : s.first_pair[t + 1];
    if (pass.lanes) {
      pair_lanes_own<Cohesive, Dim>(in, range, a, pass.pairs, k, stop, worst);
      k = stop;
    }
    for (; k < stop; ++k) {
      Pair<Dim>& pr = pass.pairs[k];
      const std::size_t i = static_cast<std::size_t>(pr.i), j = static_cast<std::size_t>(pr.j);
      const double delta = pair_contact<Cohesive>(
          law, range, dt, a, pr,
          [&](typename Push::Kind kind, const Vec<Dim>& f, const auto& ti, const auto& tj) {
            force[i] += f;
            force[j] -= f;
            if (kind == Push::full) {
              torque[i] -= ti;
              torque[j] -= tj;
            }
          });
      if (delta > 0.0) worst.offer(delta, std::min(a.radius[i], a.radius[j]), k, pr.i);
    }
    if (c < s.first_cross[t + 1]) {
      const Pair<Dim>& pr = pass.pairs[k];
      pass.cross_push[c].add_to_i(force[pr.i], torque[pr.i]);
      ++k;
    }
  }
}

}  // namespace hopperflow::dem
