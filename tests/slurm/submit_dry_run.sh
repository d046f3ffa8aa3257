#!/usr/bin/env bash
# tools/slurm/submit without a cluster: argument errors, the array and merge commands it would
# run (chunks for MaxArraySize, the %M limit, afterany), and resubmission of unfinished shards.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
hopperflow="${HOPPERFLOW_BINARY:-$root/build/hopperflow}"
submit="$root/tools/slurm/submit"
tiny="$root/tests/data/sweeps/tiny.json"
work="$(mktemp -d /tmp/hopperflow-submit.XXXXXX)"
trap 'rm -rf "$work"' EXIT
fails=0
check() {  # description, then a command that must succeed
  local what="$1"
  shift
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what" >&2; fails=$((fails + 1)); fi
}
refused() {  # expected text, then submit's arguments: exit 2 and the text on stderr
  local expect="$1" rc=0
  shift
  "$submit" "$@" --hopperflow "$hopperflow" --dry-run >/dev/null 2>"$work/err" || rc=$?
  [[ $rc -eq 2 ]] && grep -qF -- "$expect" "$work/err"
}

check "refuses a missing --tasks" refused "--tasks is required" "$tiny"
check "refuses --tasks 0" refused "--tasks: must be a positive integer" "$tiny" --tasks 0
check "refuses a missing sweep file" refused "no file" "$work/none.json" --tasks 2
check "refuses a bad sweep" refused "not a valid sweep" "$root/tests/data/sweeps/bad-mode.json" --tasks 2
check "refuses an unknown option" refused "unknown option" "$tiny" --tasks 2 --tsks 3

out="$("$submit" "$tiny" --tasks 8 --max-running 2 --max-array-size 3 --cpus 4 --partition short \
  --time 1:00:00 --dir "$work/run" --hopperflow "$hopperflow" --dry-run 2>"$work/err")"
check "chunks of MaxArraySize, each with the %M limit" grep -q \
  -e "--array=0-2%2 --export=ALL,HF_SHARD_OFFSET=0 " <<<"$out"
check "second chunk from offset 3" grep -q -e "--array=0-2%2 --export=ALL,HF_SHARD_OFFSET=3 " <<<"$out"
check "last chunk of two tasks from offset 6" grep -q -e "--array=0-1%2 --export=ALL,HF_SHARD_OFFSET=6 " <<<"$out"
check "merge after all chunks (afterany)" grep -q -e "--dependency=afterany:<array job 0>:<array job 1>:<array job 2>" <<<"$out"
check "CPUs per task in the script" grep -q -e "#SBATCH --cpus-per-task=4" <<<"$out"
check "partition in the script" grep -q -e "#SBATCH --partition=short" <<<"$out"
check "time limit in the script" grep -q -e "#SBATCH --time=1:00:00" <<<"$out"
check "threads from SLURM_CPUS_PER_TASK" grep -q -e '--threads "${SLURM_CPUS_PER_TASK:-1}"' <<<"$out"
check "shard from the array task id" grep -q -e 'I=$(( ${HF_SHARD_OFFSET:-0} + SLURM_ARRAY_TASK_ID ))' <<<"$out"
check "a dry run writes nothing" test ! -e "$work/run"

# All four shards done: only the merge is submitted; then shards 1 and 3 lost.
mkdir -p "$work/run"
for i in 0 1 2 3; do
  "$hopperflow" sweep "$tiny" --shard "$i/4" --db "$work/run/shard-$i-of-4.sqlite" --quiet 2>/dev/null
done
sqlite() { "$hopperflow" status --db "$1" | grep -qx complete; }
check "shard databases complete" sqlite "$work/run/shard-2-of-4.sqlite"
out="$("$submit" "$tiny" --tasks 4 --dir "$work/run" --hopperflow "$hopperflow" --dry-run 2>"$work/err")"
check "nothing to run when all shards are complete" grep -q "0 to run (4 complete)" "$work/err"
check "then only the merge, without a dependency" grep -qx "sbatch --parsable $work/run/merge.sbatch" <<<"$out"
rm "$work/run/shard-1-of-4.sqlite" "$work/run/shard-3-of-4.sqlite"
out="$("$submit" "$tiny" --tasks 4 --max-running 3 --dir "$work/run" --hopperflow "$hopperflow" --dry-run 2>"$work/err")"
check "missing shards 1 and 3 resubmitted alone" grep -q -e "--array=1,3%3 " <<<"$out"
check "their count reported" grep -q "2 to run (2 complete)" "$work/err"
# An existing but unfinished shard (a cell put back to pending) is resubmitted too.
sqlite3 "$work/run/shard-2-of-4.sqlite" "UPDATE cells SET status = 'pending' WHERE cell_id = (SELECT MIN(cell_id) FROM cells)"
out="$("$submit" "$tiny" --tasks 4 --dir "$work/run" --hopperflow "$hopperflow" --dry-run 2>"$work/err")"
check "an unfinished shard is resubmitted with the missing ones" grep -q -e "--array=1-3%4 " <<<"$out"
# Shards of another definition in the same folder are refused.
other="$root/tests/data/sweeps/tiny-other.json"
check "shards of another definition in --dir are refused" refused "belongs to another definition" "$other" --tasks 4 --dir "$work/run"
check "a --dir with a space is refused" refused "must not contain spaces" "$tiny" --tasks 2 --dir "$work/with space"

[[ $fails -eq 0 ]] || { echo "$fails check(s) failed" >&2; exit 1; }
echo "PASS: submit dry run"
