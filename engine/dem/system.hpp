// The DEM system: particles, walls, the contact law and the half-step leap-frog integrator
// (paper section 3.1). One driver loop, written once for 2D and 3D (template on the dimension)
// and compiled with and without cohesion, so k_na = 0 costs no cohesion work.
//
// Leap-frog holds velocities half a step behind the positions. The dashpot needs the velocity
// of the force time: it is predicted as v(t) = v(t - dt/2) + dt/2 a(t - dt), from the force of
// the last step (second order; the half-step-old velocity makes e 11 % low at 1 us). The
// tangential spring grows by the half-step velocity, which is what moved the contact over the
// step. Torque arms reach the middle of the overlap (r_i - delta/2 and r_j - delta/2 add up to
// the distance), so contact forces and torques conserve angular momentum exactly.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/economies.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/particles.hpp"
#include "dem/phase_times.hpp"
#include "dem/scene.hpp"
#include "dem/thread_balance.hpp"
#include "dem/walls.hpp"

namespace hopperflow::dem {

// Why a run stopped early: where and when it went wrong.
struct Instability {
  bool found = false;
  double time = 0.0;   // s
  int particle = -1;   // particle id
  double value = 0.0;  // the offending overlap ratio (or NaN)
  std::string what;
};

// A contact of a particle with a wall, and its tangential history.
template <int Dim>
struct WallContact {
  int i = 0;
  Vec<Dim> delta_t = Vec<Dim>::Zero();
};

// What a contact record's particle touches: another particle, a straight wall (a wedge wall or
// the gate), a vibrator, or a front or back wall (3D).
enum class ContactBody { particle, segment, vibrator, plane };

// A force for the pictures and the arch (dem/arch.hpp): the contact point and the force without
// cohesion (paper Figs 5-13 draw elastic + friction + damping), the body touched, and the index of
// the particle the force acts on (i of a pair).
template <int Dim>
struct ContactRecord {
  Vec<Dim> point;
  Vec<Dim> force;  // on the particle (or on i of a pair), N
  ContactBody body = ContactBody::particle;
  int i = -1;     // the particle's index in the arrays
  int wall = -1;  // the wall of its kind: 0 left, 1 right (segments: then the gate), else -1
};

// What a System needs to know of its scene. No defaults of its own: dem::system_settings(Scene)
// (engine/dem/hopper.hpp) makes it from a Scene, whose defaults are the only ones.
struct SystemSettings {
  ContactLaw particle_law;      // particle-particle, with cohesion
  ContactLaw wall_law;          // particle-wall; k_na is ignored (no wall adhesion)
  double cohesion_range = 0.0;  // r_c / mean pair radius
  double skin = 0.0;            // m
  double g = 0.0;               // m/s^2, along -z
  double overlap_limit = 0.0;   // largest overlap / radius before the run is unstable
  Economies economies;  // work skipped (bitwise the same run) and the single-precision experiment
};

template <int Dim>
class System {
 public:
  using V = Vec<Dim>;
  using S = Space<Dim>;

  explicit System(const SystemSettings& settings) : set_(settings) {
    cohesive_ = (set_.particle_law.k_na > 0.0 && set_.cohesion_range > 0.0) ||
                !set_.economies.cohesionless_kernel_when_dry;
    set_threads(set_.economies.threads);
  }

  double time = 0.0;  // s; may be set (it moves the vibrators and the gate, not the lists)

  // The state is read through these; it changes only through the members below, which keep the
  // neighbour lists, the wall lists and the contact histories consistent with it.
  const Particles<Dim>& particles() const { return particles_; }
  const std::vector<SegmentWall>& segments() const { return segments_; }
  double segment_until(std::size_t s) const { return segment_until_[s]; }
  const std::vector<Vibrator>& vibrators() const { return vibrators_; }
  const std::vector<PlaneWallY>& planes() const { return planes_; }

  const SystemSettings& settings() const { return set_; }
  const std::vector<Pair<Dim>>& pairs() const { return pairs_; }
  double max_overlap_ratio() const { return max_overlap_ratio_; }
  const Instability& instability() const { return instability_; }
  long rebuilds() const { return rebuilds_; }

  // Time by phase of the steps since profiling was switched on (docs/performance.md).
  void set_profiling(bool on) {
    profiling_ = on;
    times_ = {};
  }
  const PhaseTimes& phase_times() const { return times_; }
  // Pair-list entries within reach (touching, or apart within the cohesion range) and touching, at
  // the present positions: the pair pass runs the law on these, a distance test on the others.
  struct PairCounts {
    std::size_t within = 0, touching = 0;
  };
  PairCounts pair_counts() const;

  // Threads inside a step (OpenMP); the same result to the bit at any count.
  void set_threads(int threads) {
    threads_ = std::max(1, threads);
    pair_balance_.reset(threads_);
    search_balance_.reset(threads_);
    dirty_ = true;
  }
  int threads() const { return threads_; }

  // A particle at rest (density rho, kg/m^3); the lists are rebuilt before the next step.
  void add_particle(int id, const V& x, double radius, double rho, std::uint8_t colour,
                    const V& v = V::Zero()) {
    particles_.add(id, x, radius, rho, colour);
    particles_.v.back() = v;
    dirty_ = true;
  }
  // Particles as they are (masses, velocities and spins kept), e.g. a state lifted from 2D.
  void add_particles(const Particles<Dim>& more) {
    for (std::size_t i = 0; i < more.size(); ++i) {
      particles_.add(more.id[i], more.x[i], more.radius[i], 1.0, more.colour[i]);
      particles_.v.back() = more.v[i];
      particles_.omega.back() = more.omega[i];
      particles_.inv_mass.back() = more.inv_mass[i];
      particles_.inv_inertia.back() = more.inv_inertia[i];
    }
    dirty_ = true;
  }
  // Velocities and spins do not touch the lists.
  void set_velocity(std::size_t i, const V& v) { particles_.v[i] = v; }

  // Walls, each registered once: its index in the wall lists and contact histories is the
  // order of registration, whatever its kind.
  void add_segment(const SegmentWall& w, double until = std::numeric_limits<double>::infinity()) {
    segments_.push_back(w);
    segment_until_.push_back(until);
    segment_index_.push_back(wall_count_++);
    dirty_ = true;
  }
  void add_vibrator(const Vibrator& v) {
    vibrators_.push_back(v);
    vibrator_index_.push_back(wall_count_++);
    dirty_ = true;
  }
  // The lists are rebuilt before the next step, so that a state copied at t_vib continues the
  // same way whatever frequency it is given.
  void set_vibrator_frequency(double f) {
    for (Vibrator& v : vibrators_) v.f = f;
    dirty_ = true;
  }
  void add_plane(const PlaneWallY& pl) {
    static_assert(Dim == 3, "front and back planes exist in 3D only");
    planes_.push_back(pl);
    plane_index_.push_back(wall_count_++);
    dirty_ = true;
  }

  // The same particles, walls and time under other settings, without contact history (what a
  // benchmark compares like with like).
  System fresh_copy(const SystemSettings& settings) const {
    System copy(settings);
    copy.add_particles(particles_);
    for (std::size_t k = 0; k < segments_.size(); ++k)
      copy.add_segment(segments_[k], segment_until_[k]);
    for (const Vibrator& v : vibrators_) copy.add_vibrator(v);
    if constexpr (Dim == 3)
      for (const PlaneWallY& pl : planes_) copy.add_plane(pl);
    copy.time = time;
    return copy;
  }

  // One time step of length dt (s): forces at time t from positions at t, velocities at
  // t - dt/2 and, for the dashpot, the velocities predicted at t; then v(t + dt/2) and x(t + dt).
  void step(double dt) {
    if (dirty_ || !set_.economies.rebuild_lists_on_half_skin_move) {
      PhaseClock rebuild_clock(profiling_);
      rebuild(nullptr);  // no particle has moved in the arrays: histories carried by index
      count_rebuild(rebuild_clock);
    }
    PhaseClock clock(profiling_);
    predict_velocities(dt, v_force_);
    last_dt_ = dt;
    times_.predict += clock.lap();
    if (set_.economies.single_precision_contacts) {
      clear_forces();
      if (cohesive_)
        float_pair_forces<true>(dt);
      else
        float_pair_forces<false>(dt);
    } else {
      pair_forces(dt);
    }
    times_.pairs += clock.lap();
    wall_forces(dt, clock);
    integrate(dt);
    times_.integrate += clock.lap();
    if (profiling_) {
      ++times_.steps;
      times_.particle_steps += static_cast<double>(particles_.size());
      times_.pair_entries += static_cast<double>(pairs_.size());
    }
    time += dt;
  }

  // Removes every particle for which pred(index) is true; returns how many. Contact history of
  // the others is kept.
  template <class Pred>
  int remove_if(Pred&& pred) {
    std::vector<std::size_t> doomed;
    for (std::size_t i = 0; i < particles_.size(); ++i)
      if (pred(i)) doomed.push_back(i);
    if (doomed.empty()) return 0;
    PhaseClock clock(profiling_);
    const History h = save_history();
    for (auto it = doomed.rbegin(); it != doomed.rend(); ++it) particles_.remove(*it);
    rebuild(&h);
    count_rebuild(clock);
    return static_cast<int>(doomed.size());
  }

  // Kinetic energy (J) of the particles_ whose state is finite (an unstable run may hold NaNs).
  double kinetic_energy() const {
    double e = 0.0;
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      const double ei = 0.5 * (particles_.v[i].squaredNorm() / particles_.inv_mass[i] +
                               S::norm2(particles_.omega[i]) / particles_.inv_inertia[i]);
      if (std::isfinite(ei)) e += ei;
    }
    return e;
  }

  double max_speed() const {
    double v2 = 0.0;
    for (const V& v : particles_.v)
      if (std::isfinite(v.squaredNorm())) v2 = std::max(v2, v.squaredNorm());
    return std::sqrt(v2);
  }

  // Contact forces without cohesion, for pictures; does not change the state.
  std::vector<ContactRecord<Dim>> contact_records() const {
    std::vector<ContactRecord<Dim>> out;
    const Particles<Dim>& p = particles_;
    std::vector<V> v_force(p.size());
    predict_velocities(last_dt_, v_force, 0, p.size());
    for (const Pair<Dim>& pr : pairs_) {
      Vec<Dim> h = pr.delta_t;
      ContactGeometry<Dim> g;
      double arm_i, arm_j;
      if (!pair_geometry(pr.i, pr.j, v_force, g, arm_i, arm_j)) continue;
      const ContactForce<Dim> f = contact_force<false>(set_.particle_law, g, 0.0, h);
      if (g.delta > 0.0)
        out.push_back({V(p.x[pr.i] - p.radius[pr.i] * g.n), f.without_cohesion(),
                       ContactBody::particle, pr.i});
    }
    auto law = [&](std::size_t, const ContactGeometry<Dim>& g, const Vec<Dim>& hist) {
      Vec<Dim> h = hist;
      return contact_force<false>(set_.wall_law, g, 0.0, h);
    };
    wall_pass<false>(*this, v_force, law, &out, nullptr);
    return out;
  }

 private:
  using History = std::unordered_map<std::uint64_t, V>;

  static std::uint64_t key(int a, int b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
           static_cast<std::uint32_t>(b);
  }

  // Tangential histories by particle ids, oriented from the lower id; walls by (-1 - wall, id).
  History save_history() const;

  // The lists for the current positions. The tangential histories are carried over from
  // `history` (by particle id: particles were removed, so indices moved) or, without it, from the
  // lists being replaced, whose particle indices still hold: both are sorted by index, so one merge
  // finds each surviving contact (the same values as through ids, with no hashing).
  void rebuild(const History* history);

  // A rebuild's time (the histories saved, the lists built, the histories carried over).
  void count_rebuild(PhaseClock& clock) {
    times_.rebuild += clock.lap();
    times_.rebuilds += profiling_ ? 1 : 0;
  }

  // The pieces of a rebuild, each over a range of the new pairs or of the particles.
  void carry_pair_histories(const std::vector<Pair<Dim>>& old, std::size_t lo, std::size_t hi,
                            const History* history);
  void cost_pairs(std::size_t lo, std::size_t hi);
  std::vector<std::vector<WallContact<Dim>>> wall_lists_of(std::size_t lo, std::size_t hi,
                                                           const History* history) const;

  // v at the force time from the half-step velocity and the last step's force (still in force),
  // for particles [lo, hi).
  void predict_velocities(double dt, std::vector<V>& out, std::size_t lo, std::size_t hi) const {
    const V gravity = -set_.g * up_vector<Dim>();
    // The arrays as locals, which the stores cannot alias (as in integrate).
    const V* const v = particles_.v.data();
    const V* const force = particles_.force.data();
    const double* const inv_mass = particles_.inv_mass.data();
    V* const v_force = out.data();
    for (std::size_t i = lo; i < hi; ++i)
      v_force[i] = v[i] + (0.5 * dt) * (force[i] * inv_mass[i] + gravity);
  }
  void predict_velocities(double dt, std::vector<V>& out) {
    out.resize(particles_.size());
    for_particle_ranges(
        [&](std::size_t lo, std::size_t hi, std::size_t) { predict_velocities(dt, out, lo, hi); });
  }

  // Runs f(lo, hi, t) over the particles in ranges, one per thread t. One thread: a plain call
  // (an OpenMP region, even of one thread, costs in 2D). More: each thread takes the particles it
  // owns in the pair pass (schedule_, when it is the current one), so that a particle's data
  // stays in one core's cache through the step: on this kind of machine the two cores share no
  // cache, and a line moving between them costs about 200 ns (measured: a round trip of 430 ns).
  template <class F>
  void for_particle_ranges(F&& f) const {
    const std::size_t n = particles_.size();
    if (threads_ == 1) {
      f(0, n, 0);
      return;
    }
    const std::size_t T = static_cast<std::size_t>(threads_);
    const std::vector<std::size_t>& owned = schedule_.first_particle;
    const bool current = schedule_current();
    const std::ptrdiff_t parts = static_cast<std::ptrdiff_t>(T);
#pragma omp parallel for num_threads(threads_) schedule(static, 1)
    for (std::ptrdiff_t k = 0; k < parts; ++k) {
      const std::size_t t = static_cast<std::size_t>(k);
      f(current ? owned[t] : n * t / T, current ? owned[t + 1] : n * (t + 1) / T, t);
    }
  }

  // True if schedule_ shares the present particles among the present number of threads (it is
  // rebuilt with the pair list, so it can lag behind a removal or a change of threads).
  bool schedule_current() const {
    const std::vector<std::size_t>& owned = schedule_.first_particle;
    return schedule_.threads == threads_ &&
           owned.size() == static_cast<std::size_t>(threads_) + 1 &&
           owned.back() == particles_.size();
  }

  void clear_forces() {
    for (V& f : particles_.force) f.setZero();
    for (auto& t : particles_.torque) t = S::zero_spin();
  }

  static V lift(const Vec2& n) {
    return make_vec<Dim>(n.x(), 0.0, n.y());
  }

  // Geometry of pair (i, j) seen from i, with the torque arms to the middle of the overlap;
  // false if beyond the cohesion reach.
  bool pair_geometry(int i, int j, const std::vector<V>& v_force, ContactGeometry<Dim>& g,
                     double& arm_i, double& arm_j) const {
    const Particles<Dim>& p = particles_;
    const V d = p.x[i] - p.x[j];
    const double ri = p.radius[i], rj = p.radius[j];
    const double r_c = set_.cohesion_range * 0.5 * (ri + rj);
    const double reach = ri + rj + (cohesive_ ? r_c : 0.0);
    const double dist2 = d.squaredNorm();
    if (dist2 >= reach * reach || dist2 == 0.0) return false;
    const double dist = std::sqrt(dist2);
    g.n = d * (1.0 / dist);
    g.delta = ri + rj - dist;
    g.r_c = r_c;
    arm_i = ri - 0.5 * g.delta;
    arm_j = rj - 0.5 * g.delta;
    // v_i - v_j + omega_i x (-arm_i n) - omega_j x (arm_j n), with one cross product.
    g.v_rel = p.v[i] - p.v[j] - S::cross(arm_i * p.omega[i] + arm_j * p.omega[j], g.n);
    g.v_n = (v_force[i] - v_force[j]).dot(g.n);
    return true;
  }

  // The production pass (engine/dem/pair_kernel.hpp) on threads_ threads: the pairs' sums are
  // the particles' forces and torques (no other pass has touched them yet this step).
  void pair_forces(double dt);

  // The single-precision experiment of `hopperflow bench accuracy`: the contact law in float.
  template <bool Cohesive>
  void float_pair_forces(double dt) {
    Particles<Dim>& p = particles_;
    double worst = 0.0;
    int worst_i = -1;
    for (Pair<Dim>& pr : pairs_) {
      ContactGeometry<Dim> g;
      double arm_i, arm_j;
      if (!pair_geometry(pr.i, pr.j, v_force_, g, arm_i, arm_j)) {
        pr.delta_t.setZero();
        continue;
      }
      using VF = Eigen::Matrix<float, Dim, 1>;
      const ContactGeometryT<VF> gf{g.n.template cast<float>(), static_cast<float>(g.delta),
                                    static_cast<float>(g.r_c), g.v_rel.template cast<float>(),
                                    static_cast<float>(g.v_n)};
      VF history = pr.delta_t.template cast<float>();
      const ContactForceT<VF> f =
          contact_force<Cohesive>(set_.particle_law, gf, static_cast<float>(dt), history);
      pr.delta_t = history.template cast<double>();
      const V total = f.total().template cast<double>();
      const V tangential = f.tangential.template cast<double>();
      p.force[pr.i] += total;
      p.force[pr.j] -= total;
      const auto t = S::torque(g.n, tangential);  // n x F_t
      p.torque[pr.i] -= arm_i * t;
      p.torque[pr.j] -= arm_j * t;
      const double r_min = std::min(p.radius[pr.i], p.radius[pr.j]);
      if (g.delta > worst * r_min) worst = g.delta / r_min, worst_i = pr.i;  // rarely divides
    }
    note_overlap(worst, worst_i);
  }

  void wall_forces(double dt, PhaseClock& clock) {
    auto law = [&](std::size_t, const ContactGeometry<Dim>& g, Vec<Dim>& hist) {
      return contact_force<false>(set_.wall_law, g, dt, hist);
    };
    wall_pass<true>(*this, v_force_, law, nullptr, &clock);
  }

  // One pass over every wall contact within reach. Apply = true: forces, torques, histories and
  // overlap tracking (Self = System); Apply = false: records for pictures (Self = const System).
  // With a clock, each kind of wall's time is added to the phase times.
  template <bool Apply, class Self, class Law>
  static void wall_pass(Self& self, const std::vector<V>& v_force, Law&& law,
                        std::vector<ContactRecord<Dim>>* out, PhaseClock* clock);

  void note_overlap(double ratio, int index) {
    if (ratio > max_overlap_ratio_) max_overlap_ratio_ = ratio;
    if (ratio > set_.overlap_limit && !instability_.found)
      instability_ = {true, time, particles_.id[static_cast<std::size_t>(index)], ratio,
                      "overlap / radius exceeded the limit"};
  }

  // Advances velocities and positions by dt; marks the lists dirty once a particle has moved half
  // the skin, and the run unstable at a non-finite position.
  void integrate(double dt);

  SystemSettings set_;
  bool cohesive_ = true;
  bool dirty_ = true;
  Particles<Dim> particles_;
  std::vector<SegmentWall> segments_;
  std::vector<double> segment_until_;  // each segment exists while time < until (the gate)
  std::vector<Vibrator> vibrators_;
  std::vector<PlaneWallY> planes_;  // 3D only
  // Each wall's index in wall_lists_ and in the history keys, by kind.
  std::vector<std::size_t> segment_index_, vibrator_index_, plane_index_;
  std::size_t wall_count_ = 0;
  std::vector<Pair<Dim>> pairs_;
  std::vector<Pair<Dim>> old_pairs_;     // the list the last rebuild replaced
  CellListScratch<Dim> search_scratch_;  // the cell search's arrays, kept between rebuilds
  std::vector<std::vector<WallContact<Dim>>> wall_lists_;
  std::vector<std::vector<WallContact<Dim>>> old_walls_;  // the lists a rebuild replaces
  std::vector<V> x_at_rebuild_;
  std::vector<V> v_force_;  // velocities predicted at the force time, for the dashpot
  PairSchedule schedule_;   // the pairs shared among the threads
  ThreadBalance pair_balance_, search_balance_;  // the threads' measured speeds
  std::vector<double> pair_cost_;          // of each pair, for the schedule (more than one thread)
  std::vector<PairPush<Dim>> cross_push_;  // the cross pairs' contributions
  std::vector<OverlapMark> marks_;         // each thread's largest overlap
  std::vector<int> moved_by_range_;        // integrate: a particle left its half skin, by range
  double last_dt_ = 0.0;                   // s
  double max_overlap_ratio_ = 0.0;
  Instability instability_;
  long rebuilds_ = 0;
  bool profiling_ = false;
  PhaseTimes times_;
  int threads_ = 1;
};

}  // namespace hopperflow::dem

// The member functions that build and walk the contact lists.
#include "dem/system_lists.hpp"  // IWYU pragma: export
