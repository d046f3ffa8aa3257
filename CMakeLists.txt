cmake_minimum_required(VERSION 3.25)
project(hopperflow VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# compile_commands.json, for the clang-tidy test (tests/style/clang_tidy.sh) and editors.
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HOPPERFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HOPPERFLOW_TESTS "Build the test suite" ON)
option(HOPPERFLOW_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(valijson REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

# Warnings are errors in our own code; sanitizers on request.
add_library(hopperflow_options INTERFACE)
target_compile_options(hopperflow_options INTERFACE -Wall -Wextra -Wpedantic -Werror)
# No code here reads errno after a math function. Without -fno-math-errno, GCC follows each
# sqrtsd with a compare and a jump to a call of libm's sqrt (which sets errno for a negative
# argument): the 3D pair pass held three such calls, and without them it is smaller and faster
# (docs/performance.md). The results are the same to the bit.
target_compile_options(hopperflow_options INTERFACE -fno-math-errno)
if(HOPPERFLOW_NATIVE)
  # No fused multiply-adds (GCC 12 contracts a * b + c in C++ by default): the native build gives
  # the same results to the bit as the portable one. On a CPU with AVX-512, GCC 12 warns that
  # _mm256_undefined_pd's deliberately undefined value (its own avx512fintrin.h, through Eigen's
  # 3x3 eigensolver) may be used uninitialized: a false positive that stopped the native build.
  target_compile_options(hopperflow_options INTERFACE -march=native -ffp-contract=off
                                                      -Wno-maybe-uninitialized)
endif()
if(HOPPERFLOW_SANITIZE)
  target_compile_options(hopperflow_options INTERFACE -fsanitize=address,undefined
                                                      -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # With the sanitizers at -O2/-O3, GCC 12 warns that std::regex's std::function members (in
  # valijson, through io/schemas.cpp) may be used uninitialized, in its own headers: a false
  # positive that stopped the Release sanitizer build.
  target_compile_options(hopperflow_options INTERFACE -Wno-maybe-uninitialized)
  target_link_options(hopperflow_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(engine)
add_subdirectory(sweeps)
add_subdirectory(tools/hopperflow)

if(HOPPERFLOW_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
