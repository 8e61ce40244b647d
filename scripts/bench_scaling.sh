#!/usr/bin/env bash
# The scaling table of make bench (also runnable alone): bench_scaling, one
# process per sheet size, for sheets of about 6e3, 5e4, 4e5 and 1e6
# particles (the default experiment scaled with R_p, q0 fixed), a few load
# steps each at the default load step, and the time to solution of the
# default experiment (eps 0 -> 1, 200 steps) when BENCH_TTS_FULL=1.  Prints
# the load average before every row: on a shared machine it says what a
# figure is worth.  docs/performance.md explains the columns.
#
#   DCONE_BUILD_DIR   where bench_scaling and dcone are (default build)
#   BENCH_QUICK=1     sizes "5815:2 5e4:0" (N:STEPS[:PCG]; STEPS 0: analysis
#                     only; PCG: newton_pcg, conjugate-gradient iterations
#                     on an earlier factorization, default 0)
#   BENCH_SCALE_SIZES N:STEPS[:PCG] list (default "5815:3 5815:3:30 5e4:2
#                     5e4:2:30 4e5:2 4e5:2:30 1e6:2:30": two load steps of
#                     each size but the smallest, both solvers up to 4e5
#                     (4e5 factorizing: 5.4 min measured; with CG not
#                     measured since the lip change), the 1e6 sheet with conjugate
#                     gradients only (21.6 min, 14.5 GB); docs/performance.md)
#   BENCH_TTS_FULL=1  also time 'dcone run' of the default experiment
set -euo pipefail
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${DCONE_BUILD_DIR:-$src/build}
[ -x "$build/bench_scaling" ] || { echo "bench_scaling.sh: no $build/bench_scaling (run make build)" >&2; exit 1; }
if [ "${BENCH_QUICK:-0}" = 1 ]; then sizes=${BENCH_SCALE_SIZES:-"5815:2 5e4:0"}
else sizes=${BENCH_SCALE_SIZES:-"5815:3 5815:3:30 5e4:2 5e4:2:30 4e5:2 4e5:2:30 1e6:2:30"}; fi
load() { cut -d' ' -f1-3 /proc/loadavg; }
echo
echo "== scaling: default experiment scaled with R_p (q0 = 0.75 mm, dd = 0.02 mm), OMP_NUM_THREADS=1, $(nproc) cores"
printf '| %9s | %9s | %9s | %8s | %8s | %7s | %4s | %7s | %8s | %7s | %7s | %7s | %7s | %8s | %14s |\n' \
	particles dofs nnz_L GFlop/fact setup_s steps pcg s/step it/step fact/step cg/step B/p_H B/p_L peak_MB load
for sz in $sizes; do
	IFS=: read -r n k pcg <<<"$sz"
	pcg=${pcg:-0} l=$(load)
	line=$(OMP_NUM_THREADS=1 "$build/bench_scaling" "$n" "$k" "newton_pcg=$pcg") ||
		{ echo "bench_scaling $n $k newton_pcg=$pcg failed" >&2; continue; }
	get() { tr ' ' '\n' <<<"$line" | awk -F= -v k="$1" '$1 == k { print $2 }'; }
	printf '| %9s | %9s | %9s | %8s | %8s | %7s | %4s | %7s | %8s | %7s | %7s | %7s | %7s | %8s | %14s |\n' \
		"$(get particles)" "$(get dofs)" "$(get nnz_L)" "$(get gflop_factor)" "$(get setup_s)" \
		"$(get steps)" "$(get newton_pcg)" "$(get s_per_step)" "$(get iterations_per_step)" \
		"$(get factorizations_per_step)" "$(get cg_per_step)" \
		"$(get B_per_particle_hessian)" "$(get B_per_particle_factor)" "$(get peak_rss_MB)" "$l"
done
echo "(state: 120 B/particle, five 3n double arrays; steps 0: analysis only, nnz_L and GFlop are CHOLMOD's prediction)"
if [ "${BENCH_TTS_FULL:-0}" = 1 ]; then
	tmp=$(mktemp -d "${TMPDIR:-/tmp}/dcone-tts.XXXXXX")
	l=$(load) t0=$(date +%s.%N)
	OMP_NUM_THREADS=1 "$build/dcone" run -q -o "$tmp/run" >"$tmp/out" 2>&1 || true
	t1=$(date +%s.%N)
	echo "time to solution, default experiment (eps 0 -> 1, 200 steps): $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s wall, load average before $l, after $(load)"
	grep -E '^(steps|iterations|time) ' "$tmp/out"
	rm -rf "$tmp"
fi
