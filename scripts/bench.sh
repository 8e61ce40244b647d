#!/usr/bin/env bash
# make bench: dcone against LAMMPS on the default case, from one run on one
# machine.  Every number is a figure of merit printed with the build and the
# machine it ran on; nothing here is a pass/fail test (docs/performance.md).
#
#   1. force-evaluation throughput: bench_kernels (particle-evaluations/s,
#      1 and 2 threads) beside the exported damped deck's atom-steps/s
#      (bench_md_steps MD steps, 1 and 2 MPI ranks); and the same damped
#      dynamics in dcone (dcone run protocol=damped pull_speed=0.2, one load
#      step of about as many MD steps, 1 and 2 threads): MD steps/s, equal work
#   2. time to solution over eps 0 -> eps_max at the default load step:
#      dcone run, the LAMMPS damped pull (then a hold of the clamp) and
#      LAMMPS FIRE per load step with a capped iteration count
#   3. the force at eps_max/4, /2, 3/4, 1 from each, so the work is equal
#   4. with BENCH_OLD_DCONE=path: bench/time_to_solution.sh, the same job with
#      that (older) dcone and this one alternating: wall, solver seconds,
#      counts and their ratios, force curves and events compared
#   5. scripts/bench_scaling.sh: time per load step, iterations, memory for
#      sheets of 6e3 to 1e6 particles (BENCH_SCALE_SIZES, BENCH_TTS_FULL)
#
# Environment:
#   DCONE_BIN, DCONE_BUILD_DIR  set by make bench (default build/dcone, build)
#   BENCH_QUICK=1        smoke test: eps 0 -> 0.02 (4 load steps) instead of
#                        the default experiment (eps 0 -> 1, 200 load steps),
#                        short hold and FIRE cap
#   BENCH_FIRE_STEPS     load steps of the LAMMPS FIRE row (default 40: eps
#                        0 -> 0.2; FIRE converges none of them, see below)
#   BENCH_LMP_RANKS      MPI ranks of the LAMMPS damped pull (default 2 when
#                        mpirun is there, the faster of the two here; else 1)
#   BENCH_MD_STEPS       MD steps of the throughput runs (default 2000)
#   BENCH_FIRE_MAX_ITER  FIRE iterations per load step (default 5000, quick 1000)
#   BENCH_HOLD_STEPS     MD steps of the hold (default 10 load steps' worth,
#                        quick 2)
#   BENCH_PULL_SPEED     the damped pull's clamp speed [mm/ms] (default 0.025:
#                        at 0.05 mm/ms a hold still lowers the force by 2 %,
#                        docs/validation.md; quick: 0.19, a smoke test)
#   BENCH_REPEATS        repeats of a short (< 30 s) run (default 3): medians
#   BENCH_DCONE_2T=0     skip the 2-thread dcone time-to-solution row
#   BENCH_OLD_DCONE      an older dcone to compare the time to solution with
#                        (part 4; e.g. a build of an earlier commit)
#   BENCH_KEEP=1         keep the temporary directory (its path is printed)
set -euo pipefail

# shellcheck source=scripts/lib.sh
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
[ -x "$build/bench_kernels" ] || die "no $build/bench_kernels (run make build, or set DCONE_BUILD_DIR)"
command -v lmp >/dev/null 2>&1 ||
	die "lmp (LAMMPS) is not on PATH: install Debian's lammps package (apt-get install lammps) or put lmp on PATH"
hold_in=$src/bench/lmp_hold.in
[ -f "$hold_in" ] || die "missing $hold_in"

quick=${BENCH_QUICK:-0}
if [ "$quick" = 1 ]; then
	eps_max=0.02 steps=4 variant="QUICK (BENCH_QUICK=1): eps 0 -> 0.02, 4 load steps"
	fire_cap=${BENCH_FIRE_MAX_ITER:-1000} hold_loads=${BENCH_HOLD_LOADS:-2}
	# a smoke test: 0.19 mm/ms (dcone's auto speed before 2026-12-15; the auto
	# 0.0096 would make this row 20 times longer), far from quasi-static
	pull_opt=(--pull-speed "${BENCH_PULL_SPEED:-0.19}")
	fire_eps=$eps_max fire_steps=$steps
else
	eps_max=1 steps=200 variant="FULL: the default experiment, eps 0 -> 1 in 200 load steps"
	fire_cap=${BENCH_FIRE_MAX_ITER:-5000} hold_loads=${BENCH_HOLD_LOADS:-10}
	pull_opt=(--pull-speed "${BENCH_PULL_SPEED:-0.025}")
	# FIRE does not converge a load step in 5000 iterations (docs/lammps.md):
	# its row covers the first BENCH_FIRE_STEPS load steps only
	fire_steps=${BENCH_FIRE_STEPS:-40}
	fire_eps=$(awk -v n="$fire_steps" -v s="$steps" -v e="$eps_max" 'BEGIN { print e * n / s }')
fi
md_bench=${BENCH_MD_STEPS:-2000}
repeats=${BENCH_REPEATS:-3}

bench_tmpdir bench

mpi=()
have_mpi=0
if command -v mpirun >/dev/null 2>&1; then
	have_mpi=1
	mpi=(mpirun -np 2)
	[ "$(id -u)" = 0 ] && mpi+=(--allow-run-as-root)
fi

# ---- helpers -----------------------------------------------------------------
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", b - a }'; }
# median of the arguments (numbers)
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : 0.5 * (v[NR / 2] + v[NR / 2 + 1]) }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { p = ""; if (a ~ /^>/) { p = ">"; a = substr(a, 2) } if (b == 0 || a == "" || b == "" || a == "-" || b == "-") print "-"; else printf "%s%.3g", p, a / b }'; }
# LAMMPS log: the Nth (default 1st) "Loop time" [s], timesteps/s, and the
# % of the loop in Bond / Modify / Comm
loop_time() { awk -v n="${2:-1}" '/^Loop time of/ { if (++k == n) print $4 }' "$1"; }
steps_per_s() { awk -v n="${2:-1}" '/^Performance:/ { if (++k == n) for (i = 1; i <= NF; i++) if ($(i) ~ /^timesteps\/s/) print $(i - 1) }' "$1"; }
cpu_use() { awk -v n="${2:-1}" '/CPU use with/ { if (++k == n) print $1 }' "$1"; }
section_pct() { awk -v s="$2" -v n="${3:-1}" '/^Section \|/ { k++ } k == n && $1 == s && $2 == "|" { print $NF; exit }' "$1"; }

lmp_run() { # DIR NRANKS LOG ARGS...: run lmp in DIR, prints nothing, fails loudly
	local dir=$1 np=$2 log=$3
	shift 3
	local cmd=(lmp)
	[ "$np" = 2 ] && cmd=("${mpi[@]}" lmp)
	if ! (cd "$dir" && "${cmd[@]}" -log "$log" -screen none "$@" >"$log.out" 2>&1); then
		echo "bench.sh: '${cmd[*]} $*' failed in $dir; the end of its log:" >&2
		tail -n 20 "$dir/$log" "$dir/$log.out" >&2 2>/dev/null || true
		exit 1
	fi
}

# ---- machine, versions, build ----------------------------------------------------
cholmod=$(dpkg-query -W -f '${Version}' libcholmod3 2>/dev/null || echo unknown)
blas=$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 2>/dev/null || echo unknown)
lmp -h >"$tmp/lmp-h.txt" 2>/dev/null || true
lmp_version=$(awk '/Large-scale/ { sub(/^.*Simulator - /, ""); print; exit }' "$tmp/lmp-h.txt")
gcc_version=$( { gcc --version 2>/dev/null || echo "gcc unknown"; } | awk 'NR == 1')
dcone_version=$( { "$dcone" version 2>/dev/null || echo "dcone unknown"; } | awk 'NR == 1')
echo "== dcone vs LAMMPS benchmark: $variant"
echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(uname -sr)"
echo "== load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== versions: $dcone_version, LAMMPS ${lmp_version:-unknown}," \
	"$gcc_version, CHOLMOD (libcholmod3) $cholmod, BLAS $blas"
if [ -f "$build/CMakeCache.txt" ]; then
	echo "== build ($build): $(awk -F= '/^CMAKE_BUILD_TYPE:/ { t = $2 } /^CMAKE_C_FLAGS:/ { f = $2 } /^CMAKE_C_FLAGS_RELEASE:/ { r = $2 } END { print t ": " f " " r }' "$build/CMakeCache.txt")"
fi

# ---- 1. force-evaluation throughput -------------------------------------------
echo
echo "== 1. force kernels (bench_kernels)"
"$build/bench_kernels" | tee "$tmp/kernels.txt"
kern1=$(awk '$6 ~ /^thread/ && $5 == 1 { print $9; exit }' "$tmp/kernels.txt")
kern2=$(awk '$6 ~ /^thread/ && $5 == 2 { print $9; exit }' "$tmp/kernels.txt")
[ -n "$kern1" ] || die "could not read bench_kernels' default-sheet rate from its output"

echo
echo "== 1b. LAMMPS: the exported damped deck, $md_bench MD steps, $repeats repeats per rank count"
"$dcone" export-lammps -o "$tmp/lmp-tp" >"$tmp/export-tp.txt" || die "dcone export-lammps failed"
natoms=$(awk '/ atoms$/ { print $1; exit }' "$tmp/lmp-tp/data.dcone")
declare -A lrate lbond lmod lcomm lcpu
for np in 1 2; do
	if [ "$np" = 2 ] && [ "$have_mpi" = 0 ]; then
		echo "  mpirun not found: the 2-rank rows are not measured"
		continue
	fi
	rates=()
	for r in $(seq "$repeats"); do
		lmp_run "$tmp/lmp-tp" "$np" "log.tp$np.$r" -in in.dcone -var md_steps "$md_bench"
		s=$(steps_per_s "$tmp/lmp-tp/log.tp$np.$r")
		rates+=("$(awk -v s="$s" -v n="$natoms" 'BEGIN { printf "%.4e", s * n }')")
		printf '  %d rank%s  run %d  %s timesteps/s  %s atom-steps/s  Bond %s %%  Modify %s %%  Comm %s %%  CPU use %s\n' \
			"$np" "$([ "$np" = 1 ] && echo ' ' || echo s)" "$r" "$s" "${rates[-1]}" \
			"$(section_pct "$tmp/lmp-tp/log.tp$np.$r" Bond)" "$(section_pct "$tmp/lmp-tp/log.tp$np.$r" Modify)" \
			"$(section_pct "$tmp/lmp-tp/log.tp$np.$r" Comm)" "$(cpu_use "$tmp/lmp-tp/log.tp$np.$r")"
		lbond[$np.$r]=$(section_pct "$tmp/lmp-tp/log.tp$np.$r" Bond)
		lmod[$np.$r]=$(section_pct "$tmp/lmp-tp/log.tp$np.$r" Modify)
		lcomm[$np.$r]=$(section_pct "$tmp/lmp-tp/log.tp$np.$r" Comm)
	done
	lrate[$np]=$(median "${rates[@]}")
	b=(); m=(); c=()
	for r in $(seq "$repeats"); do b+=("${lbond[$np.$r]}"); m+=("${lmod[$np.$r]}"); c+=("${lcomm[$np.$r]}"); done
	lbond[$np]=$(median "${b[@]}"); lmod[$np]=$(median "${m[@]}"); lcomm[$np]=$(median "${c[@]}")
done

echo
echo "== 1c. dcone: damped dynamics of the same sheet (dcone run protocol=damped, one load step), $repeats repeats"
declare -A mdrate
for th in 1 2; do
	rates=()
	for r in $(seq "$repeats"); do
		# pull_speed 0.2 mm/ms: one load step is about 2,100 MD steps, as many as
		# LAMMPS's $md_bench (at the auto 0.0096 mm/ms it would be twenty times more)
		OMP_NUM_THREADS=$th "$dcone" run protocol=damped pull_speed=0.2 eps_max=0.005 steps=1 dump_every=0 -j "$th" -q \
			-o "$tmp/dmd-$th-$r" >"$tmp/dmd-$th-$r.out" 2>&1 || die "dcone run protocol=damped failed: $(tail -1 "$tmp/dmd-$th-$r.out")"
		# row 1: iterations = MD steps, seconds = its wall time
		read -r nmd sec < <(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
			$c["step"] == 1 { print $c["iterations"], $c["seconds"] }' "$tmp/dmd-$th-$r/steps.csv")
		rates+=("$(awk -v m="$nmd" -v t="$sec" -v n="$natoms" 'BEGIN { printf "%.4e", m * n / t }')")
		printf '  %d thread%s  run %d  %d MD steps in %.2f s  %s atom-steps/s\n' "$th" \
			"$([ "$th" = 1 ] && echo ' ' || echo s)" "$r" "$nmd" "$sec" "${rates[-1]}"
	done
	mdrate[$th]=$(median "${rates[@]}")
done

# ---- 2. time to solution --------------------------------------------------------
# time_dcone THREADS [LIMIT]: dcone run over eps 0 -> eps_max; repeats if
# < 30 s.  With LIMIT (s) a run is stopped (SIGTERM) after LIMIT seconds and
# its row says how many load steps it finished: a lower bound.
declare -A dtime dconv
time_dcone() {
	local th=$1 limit=${2:-0} t=() r rc dt t0 t1 pre=()
	[ "$limit" != 0 ] && pre=(timeout -s TERM -k 180 "$limit")
	for r in $(seq "$repeats"); do
		rc=0
		t0=$(now)
		OMP_NUM_THREADS=$th "${pre[@]}" "$dcone" run eps_max="$eps_max" steps="$steps" -j "$th" -q \
			-o "$tmp/dcone-$th-$r" >"$tmp/dcone-$th-$r.out" 2>&1 || rc=$?
		t1=$(now)
		dt=$(elapsed "$t0" "$t1")
		if [ "$rc" = 124 ] || [ "$rc" = 137 ] || [ "$rc" = 143 ]; then
			local done_steps
			done_steps=$(awk -F, 'NR > 2 { n++ } END { print n + 0 }' "$tmp/dcone-$th-$r/steps.csv" 2>/dev/null || echo 0)
			echo "  dcone run, $th thread(s), run $r: STOPPED (at the $limit s limit, or by a signal) after $dt s, $done_steps of $steps load steps done"
			dtime[$th]=">$dt"
			dtime[$th.n]="1 (stopped, limit $limit s, after $done_steps/$steps load steps)"
			return 0
		fi
		[ "$rc" -le 1 ] || { cat "$tmp/dcone-$th-$r.out" >&2; die "dcone run failed (exit $rc)"; }
		t+=("$dt")
		echo "  dcone run, $th thread(s), run $r: $dt s, exit $rc ($([ "$rc" = 0 ] && echo 'every step converged' || echo 'a step did not converge'))"
		dconv[$th]=$(awk -F, 'NR > 1 { n++; c += $12 } END { print c "/" n }' "$tmp/dcone-$th-$r/steps.csv")
		awk -v x="$dt" 'BEGIN { exit !(x >= 30) }' && break
	done
	dtime[$th]=$(median "${t[@]}")
	dtime[$th.n]=${#t[@]}
}
echo
echo "== 2. time to solution, eps 0 -> $eps_max in $steps load steps (d step $(awk -v e="$eps_max" -v s="$steps" 'BEGIN { print 4 * e / s }') mm)"
time_dcone 1
if [ "${BENCH_DCONE_2T:-1}" = 1 ]; then
	# a limit: 2 threads on a loaded 2-core machine can be many times slower
	lim2=${BENCH_DCONE_2T_LIMIT:-$(awk -v t="${dtime[1]}" 'BEGIN { l = 3 * t; if (l < 60) l = 60; printf "%d", l }')}
	time_dcone 2 "$lim2"
fi

"$dcone" export-lammps eps_max="$eps_max" steps="$steps" "${pull_opt[@]}" -o "$tmp/lmp" >"$tmp/export.txt" ||
	die "dcone export-lammps eps_max=$eps_max steps=$steps failed"
sed 's/^/  export: /' "$tmp/export.txt"
var() { awk -v k="$1" '$1 == "variable" && $2 == k { print $4; exit }' "$tmp/lmp/in.dcone"; }
md_per=$(var md_per_step) md_steps=$(var md_steps) pull_speed=$(var pull_speed) dt_md=$(var dt)
hold_steps=${BENCH_HOLD_STEPS:-$((hold_loads * md_per))}
pull_speed=$(awk -v v="$pull_speed" 'BEGIN { printf "%g", v }') dt_md=$(awk -v v="$dt_md" 'BEGIN { printf "%.5g", v }')

lmp_ranks=${BENCH_LMP_RANKS:-$([ "$have_mpi" = 1 ] && echo 2 || echo 1)}
[ "$lmp_ranks" = 1 ] || [ "$have_mpi" = 1 ] || die "BENCH_LMP_RANKS=$lmp_ranks needs mpirun, which is not on PATH"
# damped pull, then the hold; repeats if < 30 s
dwall=() dloop=()
for r in $(seq "$repeats"); do
	rm -f "$tmp/lmp/damped.txt"
	t0=$(now)
	lmp_run "$tmp/lmp" "$lmp_ranks" "log.damped.$r" -in "$hold_in" -var hold_steps "$hold_steps"
	t1=$(now)
	w=$(elapsed "$t0" "$t1")
	l1=$(loop_time "$tmp/lmp/log.damped.$r" 1) l2=$(loop_time "$tmp/lmp/log.damped.$r" 2)
	# time to solution: the process's wall time less the hold's loop
	tts=$(awk -v w="$w" -v h="$l2" 'BEGIN { printf "%.3f", w - h }')
	dwall+=("$tts") dloop+=("$l1")
	echo "  LAMMPS damped, $lmp_ranks rank(s), run $r: pull loop $l1 s ($(steps_per_s "$tmp/lmp/log.damped.$r" 1) timesteps/s, CPU use $(cpu_use "$tmp/lmp/log.damped.$r" 1)), process $w s of which hold loop $l2 s"
	cp "$tmp/lmp/damped.txt" "$tmp/damped.$r.txt"
	awk -v x="$tts" 'BEGIN { exit !(x >= 30) }' && break
done
ldamp=$(median "${dwall[@]}") ldamp_n=${#dwall[@]}

# FIRE per load step, capped, over eps 0 -> fire_eps; repeats if < 30 s
"$dcone" export-lammps eps_max="$fire_eps" steps="$fire_steps" -o "$tmp/lmpf" >"$tmp/exportf.txt" ||
	die "dcone export-lammps eps_max=$fire_eps steps=$fire_steps failed"
fwall=()
for r in $(seq "$repeats"); do
	rm -rf "$tmp/lmpf/fire.txt" "$tmp/lmpf/snapshots"
	t0=$(now)
	lmp_run "$tmp/lmpf" 1 "log.fire.$r" -in in.dcone -var protocol fire -var max_iter "$fire_cap" -var max_eval "$fire_cap"
	t1=$(now)
	fwall+=("$(elapsed "$t0" "$t1")")
	fconv=$(awk '!/^#/ { n++; c += $11; it += $10; if ($9 > rmax) rmax = $9 } END { printf "%d/%d converged, %d iterations, largest residual %.3g N", c, n, it, rmax }' "$tmp/lmpf/fire.txt")
	echo "  LAMMPS FIRE, 1 rank, eps 0 -> $fire_eps ($fire_steps load steps), cap $fire_cap iterations/step, run $r: ${fwall[-1]} s, $fconv"
	cp "$tmp/lmpf/fire.txt" "$tmp/fire.$r.txt"
	awk -v x="${fwall[-1]}" 'BEGIN { exit !(x >= 30) }' && break
done
lfire=$(median "${fwall[@]}") lfire_n=${#fwall[@]}
fire_c=$(awk '!/^#/ { n++; c += $11 } END { print c "/" n }' "$tmp/fire.1.txt")

# ---- 3. observables ----------------------------------------------------------------
# F at eps_max * {1/4, 1/2, 3/4, 1}: dcone steps.csv (eps col 2, force col 4),
# damped.txt (eps col 4, F col 5; the pull's rows: md_step <= md_steps),
# fire.txt (eps col 3, F col 4, converged col 11)
at() { # FILE SEP EPSCOL FCOL EPS [MAXSTEPCOL MAXSTEP]
	awk -F"$2" -v ec="$3" -v fc="$4" -v e="$5" -v sc="${6:-0}" -v sm="${7:-0}" '
		/^#/ || $1 == "step" { next }
		sc && $sc + 0 > sm + 0 { next }
		{ d = $ec - e; if (d < 0) d = -d; if (d < 1e-9 * (e + 1)) { printf "%.6g", $fc; found = 1; exit } }
		END { if (!found) printf "-" }' "$1"
}
ep=(); for q in 1 2 3 4; do ep+=("$(awk -v e="$eps_max" -v q=$q 'BEGIN { print e * q / 4 }')"); done
epf=(); for q in 1 2 3 4; do epf+=("$(awk -v e="$fire_eps" -v q=$q 'BEGIN { print e * q / 4 }')"); done
dc_csv=$tmp/dcone-1-1/steps.csv
# dcone's time over FIRE's load steps: the seconds of its steps 1..fire_steps
dfire=$(awk -F, -v n="$fire_steps" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
	$c["step"] >= 1 && $c["step"] <= n { t += $c["seconds"] } END { printf "%.3f", t }' "$dc_csv")
# the hold: F at the end of the pull, halfway through the hold, at its end
f_pull=$(awk -v m="$md_steps" '!/^#/ && $1 == m { printf "%.5g", $5; exit }' "$tmp/damped.1.txt")
f_half=$(awk -v m="$((md_steps + hold_steps / 2 / md_per * md_per))" '!/^#/ && $1 == m { v = $5 } END { printf "%.5g", v }' "$tmp/damped.1.txt")
f_hold=$(awk '!/^#/ { v = $5 } END { printf "%.5g", v }' "$tmp/damped.1.txt")
hold_ms=$(awk -v n="$hold_steps" -v dt="$dt_md" 'BEGIN { printf "%.3g", n * dt }')

# ---- the table -------------------------------------------------------------------------
row() { printf '| %-74s | %12s | %12s | %10s |\n' "$@"; }
echo
echo "== results: $variant"
echo "   machine $(nproc) cores, load average now $(cut -d' ' -f1-3 /proc/loadavg); dcone build $(grep -m1 '^build:' "$tmp/kernels.txt" | cut -c8-)"
echo
row "quantity" "dcone" "LAMMPS" "dcone/LMP"
row "--------------------------------------------------------------------------" "------------" "------------" "----------"
row "1. throughput, 1 thread / 1 rank [particle-steps/s]" "$kern1" "${lrate[1]}" "$(ratio "$kern1" "${lrate[1]}")"
if [ -n "${lrate[2]:-}" ]; then
	row "1. throughput, 2 threads / 2 ranks [particle-steps/s]" "$kern2" "${lrate[2]}" "$(ratio "$kern2" "${lrate[2]}")"
	row "1. per core, 2 threads / 2 ranks [particle-steps/s/core]" \
		"$(awk -v a="$kern2" 'BEGIN { printf "%.4e", a / 2 }')" "$(awk -v a="${lrate[2]}" 'BEGIN { printf "%.4e", a / 2 }')" "$(ratio "$kern2" "${lrate[2]}")"
fi
row "1. damped MD, 1 thread / 1 rank [atom-steps/s]" "${mdrate[1]}" "${lrate[1]}" "$(ratio "${mdrate[1]}" "${lrate[1]}")"
if [ -n "${lrate[2]:-}" ]; then
	row "1. damped MD, 2 threads / 2 ranks [atom-steps/s]" "${mdrate[2]}" "${lrate[2]}" "$(ratio "${mdrate[2]}" "${lrate[2]}")"
fi
lbond1=$(awk -v r="${lrate[1]}" -v b="${lbond[1]}" 'BEGIN { if (b > 0) printf "%.4e", r * 100 / b; else print "-" }')
row "1. LAMMPS Bond section only (bond+angle), 1 rank" "$kern1" "$lbond1" "$(ratio "$kern1" "$lbond1")"
row "2. time to solution eps 0 -> $eps_max, dcone 1 thread vs LAMMPS damped ($lmp_ranks rank(s)) [s]" "${dtime[1]}" "$ldamp" "$(ratio "${dtime[1]}" "$ldamp")"
if [ -n "${dtime[2]:-}" ]; then
	row "2. time to solution eps 0 -> $eps_max, dcone 2 threads vs LAMMPS damped [s]" "${dtime[2]}" "$ldamp" "$(ratio "${dtime[2]}" "$ldamp")"
fi
row "2. eps 0 -> $fire_eps: dcone 1 thread (its steps' seconds) vs LAMMPS FIRE [s]" "$dfire" "$lfire" "$(ratio "$dfire" "$lfire")"
for e in "${ep[@]}"; do
	fd=$(at "$dc_csv" , 2 4 "$e") fl=$(at "$tmp/damped.1.txt" ' ' 4 5 "$e" 1 "$md_steps")
	row "3. F at eps = $e [N], vs LAMMPS damped" "$fd" "$fl" "$(ratio "$fd" "$fl")"
done
for e in "${epf[@]}"; do
	fd=$(at "$dc_csv" , 2 4 "$e") ff=$(at "$tmp/fire.1.txt" ' ' 3 4 "$e") fc=$(at "$tmp/fire.1.txt" ' ' 3 11 "$e")
	row "3. F at eps = $e [N], vs LAMMPS FIRE ($([ "$fc" = 1 ] && echo converged || echo NOT converged))" "$fd" "$ff" "$(ratio "$fd" "$ff")"
done
echo
echo "Notes:"
echo "- dcone throughput: bench_kernels, stretch + bend energy and forces (no ring contact, no integration), median of 7;"
echo "  LAMMPS: the whole MD step of the exported deck (bonds, angles, ring fix addforce, nve, viscous, move, store/force),"
echo "  $md_bench steps of $natoms atoms, timesteps/s x atoms from its Performance line, median of $repeats; breakdown (median %"
echo "  of the loop): 1 rank Bond ${lbond[1]} Modify ${lmod[1]} Comm ${lcomm[1]}$([ -n "${lrate[2]:-}" ] && echo "; 2 ranks Bond ${lbond[2]} Modify ${lmod[2]} Comm ${lcomm[2]}")."
echo "  The 'Bond section only' row divides LAMMPS's rate by the Bond share, the work bench_kernels does."
echo "- dcone time to solution: 'OMP_NUM_THREADS=N dcone run eps_max=$eps_max steps=$steps -j N' wall time (runs: ${dtime[1.n]} at 1 thread, median$([ -n "${dtime[2]:-}" ] && echo "; ${dtime[2.n]} at 2 threads"));"
echo "  Newton + CHOLMOD, ftol 1e-8 N; converged steps (incl. step 0): ${dconv[1]} at 1 thread."
echo "- dcone damped MD: velocity Verlet + viscous damping, the same sheet, contact and auto md_dt/md_damping as the deck;"
echo "  row 1 of 'dcone run protocol=damped pull_speed=0.2 eps_max=0.005 steps=1' (MD steps / its wall time x atoms), median of $repeats."
echo "- LAMMPS damped: $lmp_ranks rank(s), pull speed $pull_speed mm/ms (m/s), damping gamma = dcone's md_damping, dt $dt_md ms, $md_steps MD steps"
echo "  ($md_per per load step); time = lmp's wall time less the hold's loop (median of $ldamp_n; pull loop alone $(median "${dloop[@]}") s)."
echo "  Hold: clamp stopped at eps = $eps_max for $hold_steps MD steps ($hold_ms ms, fix viscous on): F $f_pull N at the end of"
echo "  the pull, $f_half N halfway, $f_hold N at the end: change $(awk -v a="$f_pull" -v b="$f_hold" 'BEGIN { printf "%+.2f %%", 100 * (b - a) / a }') over the hold,"
echo "  $(awk -v a="$f_half" -v b="$f_hold" 'BEGIN { printf "%+.2f %%", 100 * (b - a) / a }') over its second half ($(awk -v a="$f_pull" -v b="$f_hold" 'BEGIN { d = (b - a) / a; if (d < 0) d = -d; print (d < 0.01) ? "< 1 %: the pull is quasi-static to 1 %" : ">= 1 %: the damped pull is NOT quasi-static to 1 % at this speed" }'))."
echo "- LAMMPS FIRE: 1 rank, min_style fire, ftol 1e-8 N (largest force, dcone's residual), at most $fire_cap iterations and"
echo "  force evaluations per load step, no predictor; converged load steps $fire_c (median of $lfire_n runs)."
echo "  A load step that did not converge makes its time a lower bound and its force not the equilibrium's."
echo "- load average at the end: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores: the machine was shared; LAMMPS's 'CPU use' above says how much of a core it got."

echo
echo "== against the targets of docs/performance.md (figures of this run; nothing is asserted)"
tgt() { # LABEL VALUE TARGET OP
	awk -v l="$1" -v v="$2" -v t="$3" -v op="$4" 'BEGIN {
		if (v == "-" || v == "") m = "not measured"
		else if (v ~ /^[<>]/) m = "a bound only"
		else m = ((op == "<=" && v + 0 <= t + 0) || (op == ">=" && v + 0 >= t + 0)) ? "met" : "NOT met"
		printf "  %-66s %8s  (target %s %s: %s)\n", l, v, op, t, m }'
}
tgt "time to solution eps 0 -> $eps_max, dcone 1 thread / LAMMPS damped" "$(ratio "${dtime[1]}" "$ldamp")" 0.05 "<="
# both on the whole machine: LAMMPS on $lmp_ranks ranks, dcone on 2 threads (the
# Newton factorization as two domains, docs/performance.md "Two domains")
tgt "time to solution eps 0 -> $eps_max, dcone 2 threads / LAMMPS damped" "$(ratio "${dtime[2]:-}" "$ldamp")" 0.05 "<="
tgt "damped MD per core, dcone 1 thread / LAMMPS 1 rank" "$(ratio "${mdrate[1]}" "${lrate[1]}")" 3 ">="
tgt "force kernel, dcone 1 thread / LAMMPS 1 rank (whole MD step)" "$(ratio "$kern1" "${lrate[1]}")" 3 ">="
tgt "force kernel, 2 threads / 1 thread" "$(ratio "$kern2" "$kern1")" 1.7 ">="
tgt "damped MD, 2 threads / 1 thread" "$(ratio "${mdrate[2]:-}" "${mdrate[1]}")" 1.7 ">="

# ---- 4. time to solution against an older dcone, side by side -------------------
if [ -n "${BENCH_OLD_DCONE:-}" ]; then
	echo
	echo "== time to solution against $BENCH_OLD_DCONE (eps 0 -> $eps_max, $steps load steps, alternating)"
	bash "$src/bench/time_to_solution.sh" "$BENCH_OLD_DCONE" "$dcone" eps_max="$eps_max" steps="$steps"
fi

# ---- 5. scaling with the size of the sheet (no LAMMPS) ---------------------------
DCONE_BUILD_DIR=$build bash "$src/scripts/bench_scaling.sh"
