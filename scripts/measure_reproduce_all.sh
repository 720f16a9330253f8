#!/usr/bin/env bash
# Performance check of issue 11: experiments/reproduce_all.json on 1 thread, then on 2 threads,
# from empty result directories; prints each wall time, the ratio, and whether the two runs'
# per-trial rows are identical once the wall-clock fields are left out ("timing", and the
# time_to_solution of the methods that are not simulated -- exact, exact-mip, search -- which is
# their measured CPU time).
#
#   scripts/measure_reproduce_all.sh [ASYMTRE_BINARY] [WORK_DIR]
#
# Defaults: build/rel/experiments/asymtre (a Release build) and a fresh directory under /tmp.
# The times are only meaningful on an otherwise idle machine: the load average is printed
# before and after each run.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/rel/experiments/asymtre}
work=${2:-$(mktemp -d /tmp/reproduce_all.XXXXXX)}
[[ -x $bin ]] || { echo "measure_reproduce_all.sh: $bin: no such executable (build the release target asymtre first)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "measure_reproduce_all.sh: python3 is needed to compare the rows" >&2; exit 2; }
mkdir -p "$work"
declare -A wall
for t in 1 2; do
  rm -rf "$work/t$t"
  echo "load before the $t-thread run: $(cut -d' ' -f1-3 /proc/loadavg)"
  start=$(date +%s.%N)
  "$bin" experiment experiments/reproduce_all.json --out "$work/t$t" --threads "$t" > "$work/t$t.out" 2> "$work/t$t.err"
  end=$(date +%s.%N)
  wall[$t]=$(python3 -c "print(f'{$end - $start:.2f}')")
  echo "threads $t: ${wall[$t]} s wall ($bin experiment experiments/reproduce_all.json --out $work/t$t --threads $t)"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 -c "print(f'speed-up 1 -> 2 threads: {${wall[1]} / ${wall[2]}:.2f}x')"
python3 - "$work/t1" "$work/t2" <<'EOF'
import glob, json, os, sys
measured = {"exact", "exact-mip", "search"}
def rows(path):
    out = {}
    for line in open(path):
        r = json.loads(line)
        r.pop("timing", None)
        if r.get("method") in measured:
            r.pop("time_to_solution", None)
        out[r["index"]] = r
    return out
a, b = sys.argv[1], sys.argv[2]
total = differ = 0
for f in sorted(glob.glob(os.path.join(a, "*", "trials.jsonl"))):
    name = os.path.basename(os.path.dirname(f))
    ra, rb = rows(f), rows(os.path.join(b, name, "trials.jsonl"))
    bad = sorted(i for i in set(ra) | set(rb) if ra.get(i) != rb.get(i))
    total += len(ra)
    differ += len(bad)
    print(f"  {name}: {len(ra)} rows, {len(bad)} differ" + (f" (first: index {bad[0]})" if bad else ""))
print(f"rows: {total}, identical: {'yes' if differ == 0 else 'NO, ' + str(differ) + ' differ'}")
sys.exit(1 if differ else 0)
EOF
