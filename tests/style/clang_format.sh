#!/usr/bin/env bash
# Every C++ file of the tree is as .clang-format lays it out (clang-format --dry-run -Werror).
# Exit 77 (skipped, the reason printed) when clang-format is missing; ./tools/test installs it.
set -euo pipefail
cd "$(dirname "$0")/../.."
if ! command -v clang-format >/dev/null 2>&1; then
  echo "SKIP: style.clang_format: clang-format is missing (apt-get install clang-format; ./tools/test does)"
  exit 77
fi
if [ -d .git ] && command -v git >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
else
  mapfile -t files < <(find engine sweeps tools tests -name '*.cpp' -o -name '*.hpp' | sort)
fi
echo "clang-format $(clang-format --version | grep -o '[0-9][0-9.]*' | head -1): ${#files[@]} files"
clang-format --dry-run -Werror "${files[@]}"
echo "all ${#files[@]} files formatted"
