// The contact law of paper section 3.1, eqs 13-16, as a stateless kernel: parameters built once,
// a geometry per contact, and one inline function per physics role. Particle-particle and
// particle-wall contacts go through the same law; walls have no cohesion (k_na = 0).
//
//   F_n = k_n delta_n - k_na delta_na - c_n v_n      (eq 13)
//   F_t = k_t delta_t, capped at mu F_ne              (eqs 14-16, c_t = 0)
//
// delta_n is the overlap (negative: a gap); the attractive fields overlap by
// delta_na = delta_n + r_c while delta_n > -r_c, so the pull-off force is k_na r_c (SPEC section
// 3). Damping and friction act only while the surfaces touch (delta_n > 0).
#pragma once

#include "dem/vec.hpp"

namespace hopperflow::dem {

// The parameters of one law; no defaults here: they come from a Scene (dem::system_settings).
struct ContactLaw {
  double k_n = 0.0;   // normal stiffness, N/m
  double k_na = 0.0;  // cohesive stiffness, N/m (0 for walls)
  double c_n = 0.0;   // normal damping, N s/m
  double k_t = 0.0;   // tangential stiffness, N/m
  double mu = 0.0;    // Coulomb friction coefficient
};

// The law is written once for any vector type V (Eigen, double or float): double is the
// production kernel; float serves the precision experiment of `hopperflow bench accuracy`.

// Geometry of one contact, seen from particle i.
template <class V>
struct ContactGeometryT {
  using S = typename V::Scalar;
  V n;      // unit normal pointing from the other body to particle i
  S delta;  // normal overlap, m (negative: a gap)
  S r_c;    // cohesion range of the pair, m (0 for walls)
  V v_rel;  // velocity of i's surface relative to the other's at the contact point over the
            // last step (the half-step velocity: what moved the contact), m/s
  S v_n;    // normal relative velocity at the force time (< 0 approaching), m/s: the dashpot's
};
template <int Dim>
using ContactGeometry = ContactGeometryT<Vec<Dim>>;

// Force on particle i, split by role (the pictures draw everything but cohesion).
template <class V>
struct ContactForceT {
  using S = typename V::Scalar;
  V n;             // the contact normal, from the other body to i
  S normal = 0;    // elastic + damping along n, N
  S cohesion = 0;  // attraction, acting along -n, N (>= 0)
  S elastic = 0;   // F_ne = k_n delta_n, N (>= 0)
  V tangential;    // friction, in the tangent plane, N
  V total() const { return (normal - cohesion) * n + tangential; }
  V without_cohesion() const { return normal * n + tangential; }
};
template <int Dim>
using ContactForce = ContactForceT<Vec<Dim>>;

// eq 13, first term: Hooke's law on the overlap.
template <class S>
inline S elastic_normal_force(const ContactLaw& law, S delta) {
  return static_cast<S>(law.k_n) * delta;
}

// eq 13, second term: linear attraction over the range r_c around touching.
template <class S>
inline S cohesive_force(const ContactLaw& law, S delta, S r_c) {
  return delta > -r_c ? static_cast<S>(law.k_na) * (delta + r_c) : S(0);
}

// eq 13, third term: the dashpot -c_n v_n (v_n < 0 when approaching), as the step's impulse.
// Over the step's interval [t - dt/2, t + dt/2] the dashpot gives c_n times the change of the
// positive part of the overlap, c_n [delta+(t + dt/2) - delta+(t - dt/2)], with delta(t +- dt/2)
// = delta -+ v_n dt/2 from the velocity at the force time: -c_n v_n while the surfaces touch
// through the whole interval, and only the touching part of it in the step where contact begins
// or ends. A full -c_n v_n from a contact that began mid-step lowers e by up to 20 % at 1 us
// (docs/dem.md).
template <class S>
inline S damping_force(const ContactLaw& law, S delta, S v_n, S dt) {
  if (!(dt > S(0))) return -static_cast<S>(law.c_n) * v_n;  // no step: the instantaneous dashpot
  const S after = delta - S(0.5) * v_n * dt, before = delta + S(0.5) * v_n * dt;
  return static_cast<S>(law.c_n) / dt *
         ((after > S(0) ? after : S(0)) - (before > S(0) ? before : S(0)));
}

// eqs 15-16: the tangential spring on the displacement accumulated since first contact, capped at
// mu F_ne; at the cap the stored displacement is rewritten to the cap. The stored displacement is
// first rotated into the current tangent plane, keeping its length (Luding, Granular Matter 2008).
// Returns the friction force on i; updates delta_t in place.
template <class V>
[[gnu::always_inline]] inline V tangential_force(const ContactLaw& law, const V& n, const V& v_t,
                                                 typename V::Scalar elastic, typename V::Scalar dt,
                                                 V& delta_t) {
  using S = typename V::Scalar;
  const S k_t = static_cast<S>(law.k_t);
  const S old2 = delta_t.squaredNorm();
  const S along = delta_t.dot(n);
  delta_t -= along * n;
  // The rescale and the cap are factors, 1 where they do not apply (a factor of 1 changes no bit).
  // GCC still jumps around their square root and division: taking both arms with no branch costs
  // more than the jumps a large bed mispredicts. Below a relative normal part
  // of 1e-5 the length changes by under 5e-11: no rescale. (Where a factor is not taken its
  // divisor is 1, so nothing divides by zero.)
  const S new2 = delta_t.squaredNorm();
  const bool rescale = along * along > S(1e-10) * old2 && new2 > S(0);
  delta_t *= rescale ? std::sqrt(old2 / (rescale ? new2 : S(1))) : S(1);
  delta_t += v_t * dt;
  V f = -k_t * delta_t;
  const S cap = static_cast<S>(law.mu) * elastic;
  const S f2 = f.squaredNorm();
  const bool capped = f2 > cap * cap;
  f *= capped ? cap / std::sqrt(capped ? f2 : S(1)) : S(1);
  const V rewritten = f / -k_t;
  for (int k = 0; k < V::RowsAtCompileTime; ++k) delta_t[k] = capped ? rewritten[k] : delta_t[k];
  return f;
}

// The whole law for one contact. Cohesive = false compiles the attraction out (walls, k_na = 0).
template <bool Cohesive, class V>
[[gnu::always_inline]] inline ContactForceT<V> contact_force(const ContactLaw& law,
                                                             const ContactGeometryT<V>& g,
                                                             typename V::Scalar dt, V& delta_t) {
  using S = typename V::Scalar;
  ContactForceT<V> f;
  f.n = g.n;
  if constexpr (Cohesive) f.cohesion = cohesive_force(law, g.delta, g.r_c);
  if (g.delta <= S(0)) {  // apart: no spring, no dashpot, no friction; history erased
    f.tangential.setZero();
    delta_t.setZero();
    return f;
  }
  f.elastic = elastic_normal_force(law, g.delta);
  f.normal = f.elastic + damping_force(law, g.delta, g.v_n, dt);
  // The tangential spring grows by the displacement of the last step: the half-step velocity.
  f.tangential =
      tangential_force(law, g.n, V(g.v_rel - g.v_rel.dot(g.n) * g.n), f.elastic, dt, delta_t);
  return f;
}

}  // namespace hopperflow::dem
