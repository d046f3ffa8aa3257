// How a run is computed without changing its result (work it can skip, threads inside a step),
// and one experiment that does change it. Not part of a scene: a scene says what to simulate,
// these only how cheaply; the benchmarks and tests switch them (hopperflow bench savings,
// tests/dem/test_stress.cpp checks each skip bitwise).
#pragma once

namespace hopperflow::dem {

struct Economies {
  bool drop_discharged_particles = true;  // remove particles once remove_below under the orifice
  bool rebuild_lists_on_half_skin_move = true;  // false: rebuild the neighbour lists every step
  bool vibrator_contacts_within_reach = true;   // false: every particle is a vibrator candidate
  bool cohesionless_kernel_when_dry =
      true;  // k_na = 0: the kernel without cohesion, pairs cut at touching
  // The experiment (hopperflow bench accuracy): the pair contact law in single precision; it
  // changes the results.
  bool single_precision_contacts = false;
  // Threads inside each step (OpenMP: `hopperflow run --threads`): the same run to the bit at
  // any count; it pays for large runs only (docs/performance.md).
  int threads = 1;
};

}  // namespace hopperflow::dem
