// The pair law in AVX-512 lanes (engine/dem/pair_lanes.hpp) against the scalar kernel, in 2D and
// 3D: the same forces, torques, histories and largest-overlap mark to the bit, on pairs made to
// fall in every branch of the law (beyond reach, apart within the cohesion range, touching with
// the history rotated and rescaled, capped at the Coulomb limit, centres at one point), and the
// same runs.
#include <bit>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <random>

#include "dem/hopper.hpp"
#include "dem/pair_kernel.hpp"
#include "skip.hpp"

using namespace hopperflow::dem;

namespace {

template <int Dim>
struct Bed {
  using Spin = typename Space<Dim>::Spin;
  std::vector<Vec<Dim>> x, v, v_force, force;
  std::vector<Spin> omega, torque;
  std::vector<double> radius;
  std::vector<Pair<Dim>> pairs;
};

// A random spin of components within +-scale/2.
template <int Dim, class Draw>
typename Space<Dim>::Spin random_spin(double scale, Draw&& u) {
  if constexpr (Dim == 3)
    return Vec<3>(scale * (u() - 0.5), scale * (u() - 0.5), scale * (u() - 0.5));
  else
    return scale * (u() - 0.5);
}

enum Kind { beyond, apart, touching, capped, same_point, kinds };

// Pairs of particles (2m, 2m + 1) placed in the kinds in turn, and pairs (2m, 2m + 3) between
// them that fall where they fall, as a list sorted by first particle: kind_count says how many of
// the first kind each got.
template <int Dim>
Bed<Dim> make_bed(double range, std::size_t pairs_made, unsigned seed,
                  std::size_t (&kind_count)[kinds]) {
  using V = Vec<Dim>;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto draw = [&] { return u(rng); };
  auto random_vec = [&](double scale) {
    V d;
    for (int k = 0; k < Dim; ++k) d[k] = scale * (u(rng) - 0.5);
    return d;
  };
  auto unit = [&] {
    const V d = random_vec(1.0);
    return V(d / d.norm());
  };
  Bed<Dim> b;
  const std::size_t n = 2 * pairs_made;
  b.radius.resize(n);
  for (double& r : b.radius) r = 4.5e-5 * (1.0 + 0.2 * u(rng));
  b.x.assign(n, V::Zero());
  for (std::size_t m = 0; m < pairs_made; ++m) {
    const std::size_t i = 2 * m, j = i + 1;
    const double sum_r = b.radius[i] + b.radius[j];
    const double reach = sum_r + range * 0.5 * sum_r;
    Kind kind = static_cast<Kind>(m % 4);
    if (m % 97 == 5) kind = same_point;
    if (kind == apart && range == 0.0) kind = beyond;
    ++kind_count[kind];
    double dist = 0.0;
    if (kind == beyond) dist = reach * (1.0 + 0.1 * u(rng));
    if (kind == apart) dist = sum_r + (reach - sum_r) * (0.05 + 0.9 * u(rng));
    if (kind == touching || kind == capped) dist = sum_r * (1.0 - 0.01 * u(rng));
    b.x[i] = V::Zero();
    b.x[i][0] = 1e-3 * static_cast<double>(m);
    for (int k = 1; k < Dim; ++k) b.x[i][k] = 2e-4 / k * u(rng);
    b.x[j] = b.x[i] + dist * unit();
  }
  for (auto* field : {&b.v, &b.v_force}) {
    field->resize(n);
    for (V& w : *field) w = random_vec(0.02);
  }
  b.omega.resize(n);
  for (auto& w : b.omega) w = random_spin<Dim>(200.0, draw);
  b.force.assign(n, V::Zero());
  b.torque.assign(n, Space<Dim>::zero_spin());
  for (std::size_t m = 0; m < pairs_made; ++m) {
    const int i = static_cast<int>(2 * m);
    // A history with a normal part (rotated and rescaled); a long one for the capped kind.
    const double length = m % 4 == static_cast<std::size_t>(capped) ? 1e-6 : 1e-9;
    b.pairs.push_back({i, i + 1, random_vec(length)});
    if (m + 1 < pairs_made) b.pairs.push_back({i, i + 3, random_vec(1e-9)});
  }
  return b;
}

template <int Dim>
struct Outcome {
  std::vector<Vec<Dim>> force;
  std::vector<typename Space<Dim>::Spin> torque;
  std::vector<Pair<Dim>> pairs;
  OverlapMark mark;
};

template <bool Cohesive, int Dim>
Outcome<Dim> pass_over(Bed<Dim> b, double range, bool lanes) {
  ContactLaw law;
  law.k_n = 500.0;
  law.k_na = Cohesive ? 50.0 : 0.0;
  law.c_n = 2e-4;
  law.k_t = 400.0;
  law.mu = 0.5;
  const PairSchedule schedule = schedule_pairs(b.pairs, b.x.size(), 1);
  const PairArrays<Dim> arrays{b.x.data(),     b.radius.data(), b.v.data(),     b.v_force.data(),
                               b.omega.data(), b.force.data(),  b.torque.data()};
  const PairPass<Dim> pass{law, range, 1e-6, arrays, b.pairs.data(), nullptr, &schedule, lanes};
  Outcome<Dim> o;
  pair_pass_own<Cohesive>(pass, 0, o.mark);
  o.force = b.force;
  o.torque = b.torque;
  o.pairs = b.pairs;
  return o;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// The same particles and histories to the bit (a 2D record's padding is not compared).
template <int Dim>
bool same_pairs(const std::vector<Pair<Dim>>& a, const std::vector<Pair<Dim>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].i != b[k].i || a[k].j != b[k].j) return false;
    for (int c = 0; c < Dim; ++c)
      if (std::bit_cast<std::uint64_t>(a[k].delta_t[c]) !=
          std::bit_cast<std::uint64_t>(b[k].delta_t[c]))
        return false;
  }
  return true;
}

template <bool Cohesive, int Dim>
void check_lanes(double range) {
  std::size_t kind_count[kinds] = {};
  const Bed<Dim> bed = make_bed<Dim>(range, 203, 11, kind_count);  // 405 pairs: a part-filled lane
  CHECK(kind_count[touching] > 40);
  CHECK(kind_count[capped] > 40);
  CHECK(kind_count[same_point] >= 2);
  const Outcome<Dim> scalar = pass_over<Cohesive>(bed, range, false);
  // The kinds the bed was made for are there: capped histories were rewritten to the cap, the
  // beyond and apart pairs' erased, the touching ones' kept.
  std::size_t erased = 0, kept = 0;
  for (const Pair<Dim>& p : scalar.pairs) (p.delta_t.squaredNorm() == 0.0 ? erased : kept) += 1;
  CHECK(erased > 60);
  CHECK(kept > 80);
  REQUIRE(scalar.mark.index >= 0);
  const Outcome<Dim> lanes = pass_over<Cohesive>(bed, range, true);
  CHECK(same_bits(lanes.force, scalar.force));
  CHECK(same_bits(lanes.torque, scalar.torque));
  CHECK(same_pairs(lanes.pairs, scalar.pairs));
  CHECK(lanes.mark.ratio == scalar.mark.ratio);
  CHECK(lanes.mark.pair == scalar.mark.pair);
  CHECK(lanes.mark.index == scalar.mark.index);
}

RunResult run_with(const Scene& s, PairKernel kernel) {
  const PairKernel before = pair_kernel();
  set_pair_kernel(kernel);
  RunResult r = run_scene(s, Economies{});
  set_pair_kernel(before);
  return r;
}

}  // namespace

TEST_CASE("the lanes give the scalar pair kernel's forces, torques, histories and mark to the bit",
          "[dem][lanes]") {
  if (!pair_lanes_supported()) {
    hopperflow::testing::skip_case("this processor has no AVX-512F and VL: the lanes are not run");
    return;
  }
  SECTION("3D, cohesive") {
    check_lanes<true, 3>(0.25);
  }
  SECTION("3D, cohesionless") {
    check_lanes<false, 3>(0.0);
  }
  SECTION("2D, cohesive") {
    check_lanes<true, 2>(0.25);
  }
  SECTION("2D, cohesionless") {
    check_lanes<false, 2>(0.0);
  }
}

TEST_CASE("a 2D or 3D run is the same to the bit with the lanes and the scalar pair kernel",
          "[dem][lanes]") {
  if (!pair_lanes_supported()) {
    hopperflow::testing::skip_case("this processor has no AVX-512F and VL: the lanes are not run");
    return;
  }
  for (const int dim : {3, 2})
    for (const double k_na : {0.02, 0.0}) {
      INFO("dim " << dim << ", k_na " << k_na);
      Scene s;
      s.dim = dim;
      s.N = 200;
      s.W = 4e-4;
      s.B = dim == 3 ? 12e-4 : 18e-4;
      s.h = 3e-4;
      s.t_open = 0.04;
      s.t_vib = 0.05;
      s.t_end = 0.1;
      s.k_na = k_na;
      const RunResult scalar = run_with(s, PairKernel::scalar);
      REQUIRE(scalar.status == RunStatus::ok);
      REQUIRE(scalar.discharged > 0);
      const RunResult lanes = run_with(s, PairKernel::lanes);
      CHECK(lanes.discharged == scalar.discharged);
      CHECK(lanes.kinetic_energy == scalar.kinetic_energy);
      CHECK(lanes.max_overlap_ratio == scalar.max_overlap_ratio);
      REQUIRE(lanes.curve.size() == scalar.curve.size());
      for (std::size_t k = 0; k < scalar.curve.size(); ++k) {
        CHECK(lanes.curve[k].fraction == scalar.curve[k].fraction);
        CHECK(lanes.curve[k].kinetic_energy == scalar.curve[k].kinetic_energy);
      }
    }
}

TEST_CASE("the pair kernel is chosen by name, and the lanes only where the processor has them",
          "[dem][kernel]") {
  CHECK(std::string(pair_kernel_name(PairKernel::scalar)) == "scalar");
  CHECK(std::string(pair_kernel_name(PairKernel::lanes)) == "lanes");
  const PairKernel before = pair_kernel();
  set_pair_kernel(PairKernel::scalar);
  CHECK(pair_kernel() == PairKernel::scalar);
  if (pair_lanes_supported()) {
    set_pair_kernel(PairKernel::lanes);
    CHECK(pair_kernel() == PairKernel::lanes);
  } else {
    CHECK_THROWS_AS(set_pair_kernel(PairKernel::lanes), std::invalid_argument);
  }
  set_pair_kernel(before);
}
