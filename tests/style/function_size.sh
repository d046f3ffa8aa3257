#!/usr/bin/env bash
# No function body of the tree over 80 lines unless its head says why in a
# NOLINTNEXTLINE(readability-function-size) comment: .clang-tidy's size rule, checked here without
# a compiler (tests/style/function_size.py) so that every test run holds it, where the clang-tidy
# profile runs only with HOPPERFLOW_LINT=1. The checker is first shown a function of 81 lines, of
# 80, and of 81 with the comment, so that a checker that finds nothing fails here.
set -euo pipefail
cd "$(dirname "$0")/../.."
check=tests/style/function_size.py
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
body() {  # a function whose body spans $1 lines, its head preceded by $2
  printf '%s\n' "namespace demo {" "$2" "template <class T>" "int f(T x) {"
  for _ in $(seq 3 "$1"); do echo "  x += 1;"; done
  printf '%s\n' "  return x;" "}" "}  // namespace demo"
}
body 81 "" > "$tmp/long.cpp"
body 80 "" > "$tmp/fits.cpp"
body 81 "// NOLINTNEXTLINE(readability-function-size): a test" > "$tmp/said.cpp"
if python3 "$check" "$tmp/long.cpp" > /dev/null; then
  echo "function_size.py: a function of 81 lines passed"; exit 1
fi
python3 "$check" "$tmp/fits.cpp" "$tmp/said.cpp" ||
  { echo "function_size.py: a function of 80 lines, or one that says why, failed"; exit 1; }
if [ -d .git ] && command -v git >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
else
  mapfile -t files < <(find engine sweeps tools tests -name '*.cpp' -o -name '*.hpp' | sort)
fi
python3 "$check" "${files[@]}"
echo "every function of ${#files[@]} files within 80 lines or saying why"
