// The particle-particle law (2D and 3D) on eight pairs at once, in AVX-512 lanes: every branch of
// the scalar kernel (pair_kernel.hpp) taken as a lane mask, each lane's arithmetic that kernel's
// operation for operation (no fused multiply-add: the translation unit is built with
// -ffp-contract=off), so a lane's result is the scalar kernel's to the bit. The pass adds the
// lanes' results in list order, as the scalar pass does (pair_kernel.hpp).
//
// The lanes take away the branches that a large bed's predictor cannot learn (docs/performance.md,
// "The branches and the layout"). Plain data only here: pair_lanes.cpp is compiled for AVX-512
// and must not share an inline function with the rest of the program.
#pragma once

#include <cstdint>

namespace hopperflow::dem {

inline constexpr int kPairLanes = 8;

// What the lanes read: the particle arrays as doubles (Dim a vector, Dim a spin in 3D and one in
// 2D), and the law.
struct PairLaneInput {
  const double* x = nullptr;
  const double* radius = nullptr;
  const double* v = nullptr;        // half-step velocity
  const double* v_force = nullptr;  // velocity at the force time
  const double* omega = nullptr;
  double k_n = 0.0, k_na = 0.0, c_n = 0.0, k_t = 0.0, mu = 0.0;
  double half_range = 0.0;  // cohesion_range * 0.5
  double dt = 0.0;
};

// What eight pairs add, lane by lane, and their new histories: a vector's components in its first
// Dim rows, a 2D spin in the first row.
struct alignas(64) PairLaneOutput {
  double total[3][kPairLanes];     // the force on i (on j: minus it)
  double torque_i[3][kPairLanes];  // subtracted from i's torque
  double torque_j[3][kPairLanes];  // subtracted from j's torque
  double history[3][kPairLanes];   // the new history (zero unless touching)
  double delta[kPairLanes];        // the overlap, where touching
  std::uint32_t touching = 0;      // lane bits: touching (the others are apart, within reach)
};

// The pairs are Pair<Dim> records (neighbour_list.hpp), 32 bytes apart: int i, int j, then the
// history, as the record's last three doubles in 3D and its last two in 2D; `pairs` points at the
// list's first record, and a pair is named by its list index. The pass picks the pairs within
// reach in scalar code (pick_within_reach, pair_kernel.hpp) and hands them to the lanes.
//
// The law on the pairs index[0 .. lanes) (lanes <= 8; `index` readable for eight entries; every
// pair within reach); the caller writes their new histories back.
template <bool Cohesive, int Dim>
void pair_lanes(const PairLaneInput& in, const void* pairs, const std::uint32_t* index,
                std::uint32_t lanes, PairLaneOutput& out);

// The explicit instantiations, for every kernel the passes call: in pair_lanes.cpp, and as stubs
// where the lanes are not built (pair_lanes_choice.cpp).
#define HOPPERFLOW_PAIR_LANES_FOR(C, Dim)                                                   \
  template void pair_lanes<C, Dim>(const PairLaneInput&, const void*, const std::uint32_t*, \
                                   std::uint32_t, PairLaneOutput&);
#define HOPPERFLOW_PAIR_LANES_INSTANTIATE \
  HOPPERFLOW_PAIR_LANES_FOR(true, 2)      \
  HOPPERFLOW_PAIR_LANES_FOR(false, 2)     \
  HOPPERFLOW_PAIR_LANES_FOR(true, 3)      \
  HOPPERFLOW_PAIR_LANES_FOR(false, 3)

// True where this processor runs AVX-512F and VL, the lanes' instruction sets
// (pair_lanes_choice.cpp, built for any x86-64).
bool pair_lanes_supported();

// Which kernel the pair passes use. Both give the same run to the bit; the lanes are the
// default where supported, and HOPPERFLOW_PAIR_KERNEL=scalar (or lanes) in the environment, read
// once, chooses; set_pair_kernel (tests, benches) overrides both. Asking for the lanes on a
// processor without them, or for a kernel by another name, throws InputError naming the variable
// (or set_pair_kernel).
enum class PairKernel { scalar, lanes };
PairKernel pair_kernel();
void set_pair_kernel(PairKernel kernel);
const char* pair_kernel_name(PairKernel kernel);

}  // namespace hopperflow::dem
