#!/usr/bin/env bash
# The Slurm test: installs slurm-wlm and munge from Debian if needed, starts a one-node cluster
# on this machine (tools/slurm/local), submits a small statistical sweep as a 4-task array with its merge
# job, waits, and checks that the merged table equals a single-process run of the same sweep;
# then that merging again and resubmitting change nothing. Stops the daemons it started.
# Exit 77 (ctest: skipped) with the reason when Slurm cannot be had here.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
hopperflow="${HOPPERFLOW_BINARY:-$root/build/hopperflow}"
sweep="$root/tests/data/sweeps/tiny-stat.json"  # statistical: rounds of replicates

skip() {
  echo "SKIP: slurm test: $*"
  exit 77
}
fail() {
  echo "FAIL: slurm test: $*" >&2
  exit 1
}

[[ "${HOPPERFLOW_SKIP_SLURM:-0}" != 1 ]] || skip "HOPPERFLOW_SKIP_SLURM=1"
[[ $(id -u) -eq 0 ]] || skip "not root: a local slurmd must run as root"
have_slurm() { command -v slurmctld && command -v slurmd && command -v munged && command -v sbatch; } >/dev/null 2>&1
if ! have_slurm; then
  command -v apt-get >/dev/null 2>&1 || skip "no apt-get to install slurm-wlm and munge"
  echo "slurm test: installing slurm-wlm and munge"
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge; } >/dev/null 2>&1 ||
    skip "apt-get could not install slurm-wlm and munge (no network or no Debian mirror?)"
  have_slurm || skip "slurm-wlm installed but its programs are missing"
fi
[[ -x "$hopperflow" ]] || fail "no hopperflow program at $hopperflow"

work="$(mktemp -d /tmp/hopperflow-slurm.XXXXXX)"
cleanup() {
  "$root/tools/slurm/local/cluster" stop "$work/cluster" || true
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 1' INT TERM  # through the EXIT trap: the daemons are stopped on ctest's timeout too
conf="$("$root/tools/slurm/local/cluster" start "$work/cluster")" || fail "the one-node cluster did not start"
eval "$conf"
echo "slurm test: one-node cluster up ($SLURM_CONF)"

wait_job() {  # job id, timeout in s
  local t=0
  while [[ -n "$(squeue -h -j "$1" 2>/dev/null)" ]]; do
    ((t < $2)) || { squeue; fail "job $1 still queued or running after $2 s"; }
    sleep 2
    t=$((t + 2))
  done
}

start=$SECONDS
"$hopperflow" sweep "$sweep" --db "$work/single.sqlite" --threads 2 --quiet 2>"$work/single.log" ||
  { cat "$work/single.log"; fail "the single-process sweep failed"; }
echo "slurm test: single-process sweep in $((SECONDS - start)) s"

start=$SECONDS
merge_id="$("$root/tools/slurm/submit" "$sweep" --tasks 4 --max-running 2 --cpus 1 --time 30:00 \
  --dir "$work/run" --hopperflow "$hopperflow")"
wait_job "$merge_id" 1500
echo "slurm test: array and merge done in $((SECONDS - start)) s"
cat "$work/run/logs/merge-$merge_id.out"
grep -q "all 4 shards complete" "$work/run/logs/merge-$merge_id.out" || fail "not every shard completed"
[[ -f "$work/run/all.sqlite" && -f "$work/run/table.md" ]] || fail "the merge job wrote no all.sqlite or table.md"
for i in 0 1 2 3; do
  grep -q "shard $i/4 of tiny-stat" "$work/run/logs/shard-$i-"*.out || fail "no log of array task $i"
done

table() { "$hopperflow" table --db "$1" --format csv; }
runs() { "$hopperflow" status --db "$1" | sed -n 's/^runs: \([0-9]*\) stored.*/\1/p'; }
diff <(table "$work/single.sqlite") <(table "$work/run/all.sqlite") ||
  fail "the merged table differs from the single-process run"
[[ "$(runs "$work/single.sqlite")" == "$(runs "$work/run/all.sqlite")" ]] || fail "run counts differ"
echo "slurm test: merged table = single-process table ($(runs "$work/run/all.sqlite") runs)"

# Merging the same shards again adds nothing.
"$hopperflow" merge --into "$work/run/all.sqlite" "$work/run"/shard-*-of-4.sqlite 2>"$work/merge2.log"
grep -q "0 runs added" "$work/merge2.log" || { cat "$work/merge2.log"; fail "a second merge added runs"; }
diff <(table "$work/single.sqlite") <(table "$work/run/all.sqlite") || fail "a second merge changed the table"

# Resubmitting after one shard is lost redoes that shard only.
rm "$work/run/shard-1-of-4.sqlite"
merge_id="$("$root/tools/slurm/submit" "$sweep" --tasks 4 --cpus 1 --dir "$work/run" --hopperflow "$hopperflow" 2>"$work/resubmit.log")"
grep -q "1 to run (3 complete)" "$work/resubmit.log" || { cat "$work/resubmit.log"; fail "resubmission did not pick shard 1 alone"; }
wait_job "$merge_id" 900
grep -q "all 4 shards complete" "$work/run/logs/merge-$merge_id.out" || fail "the resubmitted shard did not complete"
grep -q "0 runs added" "$work/run/logs/merge-$merge_id.out" || fail "the re-run shard disagreed with the merged runs"
diff <(table "$work/single.sqlite") <(table "$work/run/all.sqlite") || fail "the resubmission changed the table"
echo "slurm test: resubmission re-ran shard 1 only; table unchanged"
echo "PASS: slurm test"
