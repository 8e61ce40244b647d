#!/usr/bin/env bash
# Time to solution of a quasi-static job, an old and a new dcone side by side.
#
#   bench/time_to_solution.sh OLD_DCONE NEW_DCONE [KEY=VALUE ...]
#
# runs `dcone run KEY=VALUE ...` (default: the default experiment, eps 0 -> 1
# in 200 load steps) with each binary, alternating (old, new, old, new, ...:
# a load that changes during the session weighs on both), BENCH_REPEATS times
# each (default 2), and prints per binary the median wall time and solver
# seconds and the solver's counts (Newton iterations, factorizations, solves,
# Hessians, evaluations: the same on every repeat on one machine), the
# ratios old / new, the machine's load average before and after, and
# bench/compare_runs.py's comparison of the two runs' force curves and events
# within the solver's tolerance.  Figures of merit only: nothing here passes
# or fails (docs/performance.md).
#
# Environment: BENCH_REPEATS (default 2), BENCH_KEEP=1 keeps the run
# directories (their path is printed).
set -euo pipefail

[ $# -ge 2 ] || { echo "usage: $0 OLD_DCONE NEW_DCONE [KEY=VALUE ...]" >&2; exit 2; }
old=$1 new=$2
shift 2
for b in "$old" "$new"; do
	[ -x "$b" ] || { echo "$(basename "$0"): $b is not an executable" >&2; exit 2; }
done
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=scripts/lib.sh
DCONE_BIN=$new . "$here/../scripts/lib.sh"
repeats=${BENCH_REPEATS:-2}
bench_tmpdir tts

load() { cut -d' ' -f1-3 /proc/loadavg; }
echo "job: dcone run $* (old $old, new $new), $repeats repeats each, alternating"
echo "load average before: $(load) on $(nproc) cores"
for r in $(seq 1 "$repeats"); do
	for w in old new; do
		bin=$old
		[ $w = new ] && bin=$new
		s=$(date +%s.%N)
		if ! "$bin" run "$@" -o "$tmp/$w$r" >"$tmp/$w$r.out" 2>&1; then
			echo "$w run $r failed:" >&2
			tail -5 "$tmp/$w$r.out" >&2
			exit 1
		fi
		e=$(date +%s.%N)
		echo "$e - $s" | bc >"$tmp/$w$r.wall"
	done
done
echo "load average after:  $(load)"

# the summary's counters: "iterations N" and "time solver S s (evaluations E s
# [n], Hessians H s [n], factorizations F s [n], solves V s [n], ...)"
python3 - "$tmp" "$repeats" <<'EOF'
import re, statistics, sys
tmp, reps = sys.argv[1], int(sys.argv[2])
def figures(w, r):
    out = open(f"{tmp}/{w}{r}.out").read()
    f = {"wall s": float(open(f"{tmp}/{w}{r}.wall").read())}
    m = re.search(r"^iterations\s+(\d+)", out, re.M)
    f["iterations"] = int(m.group(1)) if m else float("nan")
    m = re.search(r"solver ([\d.]+) s", out)
    f["solver s"] = float(m.group(1)) if m else float("nan")
    for k in ("evaluations", "Hessians", "factorizations", "solves"):
        m = re.search(k + r" ([\d.]+) s \[(\d+)\]", out)
        f[k + " s"] = float(m.group(1)) if m else float("nan")
        f[k] = int(m.group(2)) if m else float("nan")
    return f
rows = {w: [figures(w, r) for r in range(1, reps + 1)] for w in ("old", "new")}
keys = ["wall s", "solver s", "factorizations s", "solves s", "Hessians s",
        "iterations", "factorizations", "solves", "Hessians", "evaluations"]
print(f"{'':18s} {'old':>12s} {'new':>12s} {'old/new':>8s}   (medians of {reps})")
for k in keys:
    o = statistics.median(x[k] for x in rows["old"])
    n = statistics.median(x[k] for x in rows["new"])
    ratio = o / n if n else float("nan")
    fmt = "{:12.2f}" if k.endswith(" s") else "{:12.0f}"
    print(f"{k:18s} {fmt.format(o)} {fmt.format(n)} {ratio:8.2f}")
EOF
echo "force curve and events, old run 1 against new run 1:"
python3 "$here/compare_runs.py" "$tmp/old1" "$tmp/new1" | grep -E 'bound|force|events|result'
