#!/usr/bin/env bash
# No C++ source of the tree is over 500 lines, unless its first lines say why in a comment holding
# "file-size:" (none does today); functions are held to 80 lines by tests/style/function_size.sh.
set -euo pipefail
cd "$(dirname "$0")/../.."
if [ -d .git ] && command -v git >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
else
  mapfile -t files < <(find engine sweeps tools tests -name '*.cpp' -o -name '*.hpp' | sort)
fi
status=0
for f in "${files[@]}"; do
  n=$(wc -l < "$f")
  if [ "$n" -gt 500 ] && ! head -5 "$f" | grep -q 'file-size:'; then
    echo "$f: $n lines (over 500, and no 'file-size:' comment saying why)"
    status=1
  fi
done
[ "$status" -eq 0 ] && echo "all ${#files[@]} files within 500 lines"
exit "$status"
