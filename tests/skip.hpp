// A test case that cannot run on this machine (a processor feature it lacks). Run by ctest, whose
// entry sets HOPPERFLOW_SKIP_EXIT and takes that exit code as a skip (SKIP_RETURN_CODE), the
// process ends with the code and prints "SKIP: why", which ./tools/test lists at the end; run by
// hand, the case warns and returns.
#pragma once

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace hopperflow::testing {

inline void skip_case(const std::string& why) {
  if (const char* code = std::getenv("HOPPERFLOW_SKIP_EXIT")) {
    std::printf("SKIP: %s\n", why.c_str());
    std::fflush(stdout);
    std::_Exit(std::atoi(code));
  }
  WARN(why);
}

}  // namespace hopperflow::testing
