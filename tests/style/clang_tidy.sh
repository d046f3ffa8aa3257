#!/usr/bin/env bash
# tests/style/clang_tidy.sh BUILD_DIR: every C++ source of the tree passes the .clang-tidy profile
# (bug-prone constructs, avoidable copies, the function-size rule), warnings as errors, compiled as
# BUILD_DIR/compile_commands.json says. Headers are checked through the sources that include them.
# Runs HOPPERFLOW_JOBS (default nproc) clang-tidy processes at once. Exit 77 (skipped, the reason
# printed) when clang-tidy or the compile database is missing; ./tools/test installs clang-tidy.
set -euo pipefail
build="$(cd "${1:-build}" && pwd)"
cd "$(dirname "$0")/../.."
if ! command -v clang-tidy >/dev/null 2>&1; then
  echo "SKIP: style.clang_tidy: clang-tidy is missing (apt-get install clang-tidy; ./tools/test does)"
  exit 77
fi
if [ ! -f "$build/compile_commands.json" ]; then
  echo "SKIP: style.clang_tidy: no $build/compile_commands.json (configure with CMake 3.25+)"
  exit 77
fi
if [ -d .git ] && command -v git >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp')
else
  mapfile -t files < <(find engine sweeps tools tests -name '*.cpp' | sort)
fi
jobs="${HOPPERFLOW_JOBS:-$(nproc)}"
echo "clang-tidy $(clang-tidy --version | grep -o '[0-9][0-9.]*' | head -1): ${#files[@]} sources, $jobs at once"
# GCC-only warning flags in the compile database (-Wno-restrict) are unknown to clang: not ours.
# clang-tidy counts the warnings it suppressed in system headers on stderr: that line is dropped
# (and a clean run prints nothing else, so grep finding no line is no failure).
set +o pipefail
printf '%s\n' "${files[@]}" |
  xargs -P "$jobs" -n 1 clang-tidy -p "$build" --quiet --extra-arg=-Wno-unknown-warning-option \
    2>&1 | { grep -v '^[0-9]* warnings\? generated\.$' || true; }
codes=("${PIPESTATUS[@]}")
set -o pipefail
if [ "${codes[1]}" -ne 0 ]; then
  echo "clang-tidy found the errors above (xargs exit ${codes[1]})"
  exit 1
fi
echo "all ${#files[@]} sources pass"
