// Which pair kernel runs (pair_lanes.hpp): built for any x86-64, so that it can ask the processor
// before a lane is run.
#include <atomic>
#include <cstdlib>
#include <string>

#include "common/input_error.hpp"
#include "dem/pair_lanes.hpp"

namespace hopperflow::dem {
namespace {

PairKernel checked(PairKernel kernel, const std::string& by) {
  if (kernel == PairKernel::lanes && !pair_lanes_supported())
    throw InputError(by, "the lanes kernel needs AVX-512F and VL, which this processor lacks");
  return kernel;
}

PairKernel from_environment() {
  const char* value = std::getenv("HOPPERFLOW_PAIR_KERNEL");
  if (value == nullptr || *value == '\0')
    return pair_lanes_supported() ? PairKernel::lanes : PairKernel::scalar;
  const std::string v = value;
  if (v == "scalar") return PairKernel::scalar;
  if (v == "lanes") return checked(PairKernel::lanes, "HOPPERFLOW_PAIR_KERNEL=lanes");
  throw InputError("HOPPERFLOW_PAIR_KERNEL", "must be scalar or lanes, not '" + v + "'");
}

// -1: not chosen yet.
std::atomic<int> chosen{-1};

}  // namespace

#if HOPPERFLOW_PAIR_LANES
bool pair_lanes_supported() {
  return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512vl") != 0;
}
#else
bool pair_lanes_supported() {
  return false;
}
// Never called: pair_kernel() is scalar where the lanes are not built.
template <bool Cohesive, int Dim>
void pair_lanes(const PairLaneInput&, const void*, const std::uint32_t*, std::uint32_t,
                PairLaneOutput&) {
  std::abort();
}
HOPPERFLOW_PAIR_LANES_INSTANTIATE
#endif

PairKernel pair_kernel() {
  int c = chosen.load(std::memory_order_relaxed);
  if (c < 0) {
    c = static_cast<int>(from_environment());
    chosen.store(c, std::memory_order_relaxed);
  }
  return static_cast<PairKernel>(c);
}

void set_pair_kernel(PairKernel kernel) {
  chosen.store(static_cast<int>(checked(kernel, "set_pair_kernel")), std::memory_order_relaxed);
}

const char* pair_kernel_name(PairKernel kernel) {
  return kernel == PairKernel::lanes ? "lanes" : "scalar";
}

}  // namespace hopperflow::dem
