// The pair law, 2D and 3D, in AVX-512 lanes (pair_lanes.hpp). Built with -mavx512f -mavx512vl
// -ffp-contract=off, and called only where pair_lanes_supported() (pair_lanes_choice.cpp, built
// for any x86-64). It includes no header with inline code of its own, so no function compiled here
// for AVX-512 can stand in for the rest of the program's.
//
// Each line follows contact_law.hpp and pair_contact (pair_kernel.hpp) in its order of
// operations: a sum of three products is (a0 b0 + a1 b1) + a2 b2 and of two a0 b0 + a1 b1, as
// Eigen's dot product and squared norm are; the 2D spin's products follow Space<2> (vec.hpp); a
// branch is a mask, both arms computed and one kept.
#include "dem/pair_lanes.hpp"

// GCC 12's AVX-512 header builds its undefined vectors as `__m512d __Y = __Y;`, which
// -Wuninitialized and -Wmaybe-uninitialized report wherever an insert (_mm512_insertf64x4)
// inlines it.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#pragma GCC diagnostic pop

namespace hopperflow::dem {
namespace {

using D = __m512d;
using M = __mmask8;

inline D add(D a, D b) {
  return _mm512_add_pd(a, b);
}
inline D sub(D a, D b) {
  return _mm512_sub_pd(a, b);
}
inline D mul(D a, D b) {
  return _mm512_mul_pd(a, b);
}
inline D div(D a, D b) {
  return _mm512_div_pd(a, b);
}
inline D all(double s) {
  return _mm512_set1_pd(s);
}
// m ? a : b, lane by lane.
inline D pick(M m, D a, D b) {
  return _mm512_mask_blend_pd(m, b, a);
}

// A vector of N components, lane by lane (3D: x, y, z; 2D: x, z).
template <int N>
struct VN {
  D c[N];
};
using V3 = VN<3>;

template <int N>
inline VN<N> add(const VN<N>& a, const VN<N>& b) {
  VN<N> r;
  for (int k = 0; k < N; ++k) r.c[k] = add(a.c[k], b.c[k]);
  return r;
}
template <int N>
inline VN<N> sub(const VN<N>& a, const VN<N>& b) {
  VN<N> r;
  for (int k = 0; k < N; ++k) r.c[k] = sub(a.c[k], b.c[k]);
  return r;
}
template <int N>
inline VN<N> scale(D s, const VN<N>& a) {
  VN<N> r;
  for (int k = 0; k < N; ++k) r.c[k] = mul(s, a.c[k]);
  return r;
}
// The same for a 2D spin, one double a lane.
inline D scale(D s, D a) {
  return mul(s, a);
}
// a0 b0 + a1 b1 (+ a2 b2), left to right, as Eigen's dot product and squared norm.
template <int N>
inline D dot(const VN<N>& a, const VN<N>& b) {
  D s = mul(a.c[0], b.c[0]);
  for (int k = 1; k < N; ++k) s = add(s, mul(a.c[k], b.c[k]));
  return s;
}
template <int N>
inline VN<N> pick(M m, const VN<N>& a, const VN<N>& b) {
  VN<N> r;
  for (int k = 0; k < N; ++k) r.c[k] = pick(m, a.c[k], b.c[k]);
  return r;
}
template <int N>
inline VN<N> zeros() {
  VN<N> r;
  for (int k = 0; k < N; ++k) r.c[k] = _mm512_setzero_pd();
  return r;
}
// -a, bit for bit (the sign flipped, -0 from +0), as C++'s unary minus.
inline D negate(D a) {
  return _mm512_castsi512_pd(
      _mm512_xor_epi64(_mm512_castpd_si512(a), _mm512_set1_epi64(std::int64_t{1} << 63)));
}

// The spins and what Space<Dim> (vec.hpp) does with them: a 3-vector in 3D, omega_y in 2D.
template <int Dim>
struct SpinOf;
template <>
struct SpinOf<3> {
  using T = V3;
  // w x r, as Eigen's cross: (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0).
  static V3 cross(const T& a, const V3& b) {
    return {{sub(mul(a.c[1], b.c[2]), mul(a.c[2], b.c[1])),
             sub(mul(a.c[2], b.c[0]), mul(a.c[0], b.c[2])),
             sub(mul(a.c[0], b.c[1]), mul(a.c[1], b.c[0]))}};
  }
  // r x F.
  static T torque(const V3& r, const V3& f) { return cross(r, f); }
};
template <>
struct SpinOf<2> {
  using T = D;
  // (w r_z, -w r_x), as Space<2>::cross.
  static VN<2> cross(T w, const VN<2>& r) { return {{mul(w, r.c[1]), mul(negate(w), r.c[0])}}; }
  // r_z F_x - r_x F_z, as Space<2>::torque.
  static T torque(const VN<2>& r, const VN<2>& f) {
    return sub(mul(r.c[1], f.c[0]), mul(r.c[0], f.c[1]));
  }
};

// Eight rows of four doubles as the four columns, lane l holding row l.
struct Columns {
  D c0, c1, c2, c3;
};
inline Columns transpose(const __m256d (&r)[kPairLanes]) {
  const D a0 = _mm512_insertf64x4(_mm512_castpd256_pd512(r[0]), r[4], 1);
  const D a1 = _mm512_insertf64x4(_mm512_castpd256_pd512(r[1]), r[5], 1);
  const D a2 = _mm512_insertf64x4(_mm512_castpd256_pd512(r[2]), r[6], 1);
  const D a3 = _mm512_insertf64x4(_mm512_castpd256_pd512(r[3]), r[7], 1);
  const D t0 = _mm512_unpacklo_pd(a0, a1), t1 = _mm512_unpackhi_pd(a0, a1);
  const D t2 = _mm512_unpacklo_pd(a2, a3), t3 = _mm512_unpackhi_pd(a2, a3);
  const __m512i even = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i odd = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  return {_mm512_permutex2var_pd(t0, even, t2), _mm512_permutex2var_pd(t1, even, t3),
          _mm512_permutex2var_pd(t0, odd, t2), _mm512_permutex2var_pd(t1, odd, t3)};
}

// A Pair<Dim> record is four doubles long: i and j (two ints in the first), then the history, in
// the last three (3D) or two (2D) doubles.
constexpr int kRecordDoubles = 4;

// Eight pair records by list index, and their particles.
struct Lanes {
  const double* record[kPairLanes];
  int i[kPairLanes], j[kPairLanes];
};

inline Lanes lanes_of(const void* pairs, const std::uint32_t (&k)[kPairLanes]) {
  Lanes l;
  for (int q = 0; q < kPairLanes; ++q) {
    l.record[q] =
        static_cast<const double*>(pairs) + kRecordDoubles * static_cast<std::uint64_t>(k[q]);
    const int* const ij = reinterpret_cast<const int*>(l.record[q]);
    l.i[q] = ij[0];
    l.j[q] = ij[1];
  }
  return l;
}

// One double a particle, by eight scalar loads: a gather costs more on the processors measured
// (docs/performance.md, "The dearer pair is the footprint").
inline D load1(const double* base, const int (&p)[kPairLanes]) {
  return _mm512_set_pd(base[p[7]], base[p[6]], base[p[5]], base[p[4]], base[p[3]], base[p[2]],
                       base[p[1]], base[p[0]]);
}

// N doubles a particle (an array of N-vectors), for the particles p[0..8), read row by row (in
// 3D a masked load reads nothing beyond the third double) and turned into lanes by shuffles.
template <int N>
inline VN<N> load(const double* base, const int (&p)[kPairLanes]);
template <>
inline V3 load<3>(const double* base, const int (&p)[kPairLanes]) {
  __m256d r[kPairLanes];
  for (int q = 0; q < kPairLanes; ++q)
    r[q] = _mm256_maskz_loadu_pd(0x7, base + 3 * static_cast<std::uint64_t>(p[q]));
  const Columns c = transpose(r);
  return {{c.c0, c.c1, c.c2}};
}
template <>
inline VN<2> load<2>(const double* base, const int (&p)[kPairLanes]) {
  __m128d r[kPairLanes];
  for (int q = 0; q < kPairLanes; ++q)
    r[q] = _mm_loadu_pd(base + 2 * static_cast<std::uint64_t>(p[q]));
  // Rows 0-3 and 4-7 side by side (x0 z0 x1 z1 ...), then their even and odd doubles.
  auto four = [&](int q) {
    const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(r[q]), r[q + 1], 1);
    const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(r[q + 2]), r[q + 3], 1);
    return _mm512_insertf64x4(_mm512_castpd256_pd512(lo), hi, 1);
  };
  const D a = four(0), b = four(4);
  const __m512i even = _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14);
  const __m512i odd = _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15);
  return {{_mm512_permutex2var_pd(a, even, b), _mm512_permutex2var_pd(a, odd, b)}};
}

template <int Dim>
inline typename SpinOf<Dim>::T load_spin(const double* base, const int (&p)[kPairLanes]) {
  if constexpr (Dim == 3)
    return load<3>(base, p);
  else
    return load1(base, p);
}

// The start of pair_contact: the separation, the radii, the cohesion range (the pairs come
// picked within reach, by the scalar kernel's test).
template <int Dim>
struct Reach {
  VN<Dim> d;
  D ri, rj, sum_r, r_c, dist2;
};

template <int Dim>
inline Reach<Dim> reach_of(const PairLaneInput& in, const Lanes& l) {
  Reach<Dim> r;
  r.d = sub(load<Dim>(in.x, l.i), load<Dim>(in.x, l.j));
  r.ri = load1(in.radius, l.i);
  r.rj = load1(in.radius, l.j);
  r.sum_r = add(r.ri, r.rj);
  r.r_c = mul(all(in.half_range), r.sum_r);
  r.dist2 = dot(r.d, r.d);
  return r;
}

inline M first_lanes(std::uint32_t n) {
  return static_cast<M>(n >= 8 ? 0xff : (1u << n) - 1);
}

// The records' histories (their last Dim doubles).
template <int Dim>
inline VN<Dim> load_history(const Lanes& l) {
  __m256d r[kPairLanes];
  for (int q = 0; q < kPairLanes; ++q) r[q] = _mm256_loadu_pd(l.record[q]);
  const Columns c = transpose(r);
  if constexpr (Dim == 3)
    return {{c.c1, c.c2, c.c3}};
  else
    return {{c.c2, c.c3}};
}

// contact_force's damping_force: the dashpot as the step's impulse.
inline D damping(const PairLaneInput& in, D delta, D v_n) {
  const D zero = _mm512_setzero_pd();
  if (!(in.dt > 0.0)) return mul(all(-in.c_n), v_n);
  const D half_vn_dt = mul(mul(all(0.5), v_n), all(in.dt));
  const D after = sub(delta, half_vn_dt), before = add(delta, half_vn_dt);
  const D after_pos = pick(_mm512_cmp_pd_mask(after, zero, _CMP_GT_OQ), after, zero);
  const D before_pos = pick(_mm512_cmp_pd_mask(before, zero, _CMP_GT_OQ), before, zero);
  return mul(all(in.c_n / in.dt), sub(after_pos, before_pos));
}

// tangential_force: the history rotated into the tangent plane, rescaled, grown by v_t dt, its
// spring capped at mu F_ne; returns the friction and leaves the new history in delta_t.
template <int N>
inline VN<N> friction(const PairLaneInput& in, const VN<N>& n, const VN<N>& v_t, D elastic,
                      VN<N>& delta_t) {
  const D zero = _mm512_setzero_pd(), one = all(1.0);
  const D old2 = dot(delta_t, delta_t);
  const D along = dot(delta_t, n);
  delta_t = sub(delta_t, scale(along, n));
  const D new2 = dot(delta_t, delta_t);
  const M rescale = _mm512_cmp_pd_mask(mul(along, along), mul(all(1e-10), old2), _CMP_GT_OQ) &
                    _mm512_cmp_pd_mask(new2, zero, _CMP_GT_OQ);
  delta_t = scale(pick(rescale, _mm512_sqrt_pd(div(old2, pick(rescale, new2, one))), one), delta_t);
  delta_t = add(delta_t, scale(all(in.dt), v_t));
  const D minus_k_t = all(-in.k_t);
  VN<N> f = scale(minus_k_t, delta_t);
  const D cap = mul(all(in.mu), elastic);
  const D f2 = dot(f, f);
  const M capped = _mm512_cmp_pd_mask(f2, mul(cap, cap), _CMP_GT_OQ);
  f = scale(pick(capped, div(cap, _mm512_sqrt_pd(pick(capped, f2, one))), one), f);
  VN<N> rewritten;
  for (int k = 0; k < N; ++k) rewritten.c[k] = div(f.c[k], minus_k_t);
  delta_t = pick(capped, rewritten, delta_t);
  return f;
}

template <int N>
inline void store(double (&to)[3][kPairLanes], const VN<N>& v) {
  for (int k = 0; k < N; ++k) _mm512_store_pd(to[k], v.c[k]);
}
inline void store(double (&to)[3][kPairLanes], D v) {
  _mm512_store_pd(to[0], v);
}

}  // namespace

template <bool Cohesive, int Dim>
void pair_lanes(const PairLaneInput& in, const void* pairs, const std::uint32_t* index,
                std::uint32_t lanes, PairLaneOutput& out) {
  using Spin = SpinOf<Dim>;
  const M valid = first_lanes(lanes);
  std::uint32_t k[kPairLanes];  // lanes past the end repeat the first
  for (std::uint32_t q = 0; q < kPairLanes; ++q) k[q] = index[q < lanes ? q : 0];
  const Lanes l = lanes_of(pairs, k);
  const Reach<Dim> r = reach_of<Dim>(in, l);
  const D zero = _mm512_setzero_pd(), one = all(1.0);
  const D dist = _mm512_sqrt_pd(r.dist2);
  const VN<Dim> n = scale(div(one, dist), r.d);
  const D delta = sub(r.sum_r, dist);
  // The pairs were picked within reach (pick_within_reach, pair_kernel.hpp): touching, or apart.
  const M touching = valid & static_cast<M>(~_mm512_cmp_pd_mask(delta, zero, _CMP_LE_OQ));

  // eq 13's attraction where the fields overlap (delta > -r_c; 0 - r_c is -r_c, exactly).
  D cohesion = zero;
  if constexpr (Cohesive)
    cohesion = pick(_mm512_cmp_pd_mask(delta, sub(zero, r.r_c), _CMP_GT_OQ),
                    mul(all(in.k_na), add(delta, r.r_c)), zero);

  // Touching: the arms, the surfaces' relative velocity, and the normal one at the force time.
  const D half_delta = mul(all(0.5), delta);
  const D arm_i = sub(r.ri, half_delta), arm_j = sub(r.rj, half_delta);
  const typename Spin::T w =
      add(scale(arm_i, load_spin<Dim>(in.omega, l.i)), scale(arm_j, load_spin<Dim>(in.omega, l.j)));
  const VN<Dim> v_rel = sub(sub(load<Dim>(in.v, l.i), load<Dim>(in.v, l.j)), Spin::cross(w, n));
  const D v_n = dot(sub(load<Dim>(in.v_force, l.i), load<Dim>(in.v_force, l.j)), n);
  const D elastic = mul(all(in.k_n), delta);
  const D normal = add(elastic, damping(in, delta, v_n));
  VN<Dim> delta_t = load_history<Dim>(l);
  const VN<Dim> f = friction(in, n, sub(v_rel, scale(dot(v_rel, n), n)), elastic, delta_t);

  // Apart: the attraction alone, (0 - cohesion) n, and the history erased.
  store(out.total,
        pick(touching, add(scale(sub(normal, cohesion), n), f), scale(sub(zero, cohesion), n)));
  const typename Spin::T t = Spin::torque(n, f);
  store(out.torque_i, scale(arm_i, t));
  store(out.torque_j, scale(arm_j, t));
  _mm512_store_pd(out.delta, delta);
  store(out.history, pick(touching, delta_t, zeros<Dim>()));
  out.touching = touching;
}

HOPPERFLOW_PAIR_LANES_INSTANTIATE

}  // namespace hopperflow::dem
