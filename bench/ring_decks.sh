#!/bin/bash
# bench/ring_decks.sh: the LAMMPS deck's two rings on the same damped pull.
#
#   bench/ring_decks.sh [DCONE_BIN] [KEY=VALUE ...]
#
# Exports the default experiment (or it with KEY=VALUE) over eps 0 -> 0.01
# (BENCH_EPS) twice, with the ring as dcone's torus (fix addforce with
# atom-style variables) and as particles (ring_model = particles: fixed
# atoms of type 3 and pair_style nm/cut), both with --protocol fire (Hooke
# without a ramp, the law both decks hold) and runs each deck's damped
# protocol (-var protocol damped) over that range on 1 and 2 MPI ranks
# (2 only where mpirun is there), pulled at BENCH_PULL_SPEED (default 0.1
# mm/ms: 8,600 MD steps on the default experiment; BENCH_MD_STEPS=N runs
# only the first N of them, for a busy machine).  Prints each run's MD steps, loop time,
# atom-steps/s (sheet atoms x MD steps / loop time: the ring's atoms are not
# counted) and the share of Pair and Modify, then the particle deck's
# speed-up over the torus deck on each rank count.  Not part of make test
# or make bench: a figure of merit, printed, never asserted.
set -eu
dcone=${1:-${DCONE_BIN:-build/dcone}}
[ $# -gt 0 ] && shift
eps=${BENCH_EPS:-0.01}
speed=${BENCH_PULL_SPEED:-0.1}
md_steps=${BENCH_MD_STEPS:-}
command -v lmp >/dev/null 2>&1 || { echo "ring_decks.sh: lmp (LAMMPS) is not on PATH" >&2; exit 2; }
[ -x "$dcone" ] || { echo "ring_decks.sh: $dcone is not an executable" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dcone-ring-decks.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mpi=()
ranks=1
if command -v mpirun >/dev/null 2>&1; then
	ranks="1 2"
	mpi=(mpirun -np 2)
	[ "$(id -u)" = 0 ] && mpi+=(--allow-run-as-root)
fi

loop_time() { awk '/^Loop time of/ { print $4; exit }' "$1"; }
steps_per_s() { awk '/^Performance:/ { for (i = 1; i <= NF; i++) if ($(i) ~ /^timesteps\/s/) print $(i - 1) }' "$1"; }
section_pct() { awk -v s="$2" '$1 == s && $2 == "|" { print $NF; exit }' "$1"; }

echo "== LAMMPS deck rings: damped pull eps 0 -> $eps at $speed mm/ms, $(lmp -h 2>/dev/null | awk '/Large-scale/ { sub(/^.*Simulator - /, ""); print; exit }')"
echo "== machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
declare -A rate
for model in torus particles; do
	"$dcone" export-lammps --protocol fire --pull-speed "$speed" eps_max="$eps" \
		ring_model="$model" "$@" \
		-o "$tmp/$model" >"$tmp/$model.export" 2>&1 ||
		{ cat "$tmp/$model.export" >&2; exit 1; }
	natoms=$(awk '/^LAMMPS data file/ { for (i = 1; i <= NF; i++) if ($(i) ~ /^particles,/) print $(i - 1); exit }' \
		"$tmp/$model/data.dcone")
	for np in $ranks; do
		cmd=(lmp)
		[ "$np" = 2 ] && cmd=("${mpi[@]}" lmp)
		cap=()
		[ -n "$md_steps" ] && cap=(-var md_steps "$md_steps")
		(cd "$tmp/$model" && "${cmd[@]}" -in in.dcone -var protocol damped "${cap[@]}" -log log.$np \
			-screen none >out.$np 2>&1) ||
			{ tail -n 20 "$tmp/$model/log.$np" >&2; exit 1; }
		log=$tmp/$model/log.$np
		sps=$(steps_per_s "$log")
		nsteps=${md_steps:-$(awk '$1 == "variable" && $2 == "md_steps" { print $4; exit }' "$tmp/$model/in.dcone")}
		rate[$model.$np]=$(awk -v a="$sps" -v n="$natoms" 'BEGIN { printf "%.3g", a * n }')
		printf '  %-9s %d rank%s  %s MD steps of %s sheet atoms in %s s  %s atom-steps/s  Pair %s %%  Modify %s %%\n' \
			"$model" "$np" "$([ "$np" = 1 ] && echo " " || echo s)" "$nsteps" "$natoms" \
			"$(loop_time "$log")" "${rate[$model.$np]}" "$(section_pct "$log" Pair)" \
			"$(section_pct "$log" Modify)"
	done
done
for np in $ranks; do
	printf '  %d rank%s: particles / torus = %s\n' "$np" "$([ "$np" = 1 ] && echo " " || echo s)" \
		"$(awk -v a="${rate[particles.$np]}" -v b="${rate[torus.$np]}" 'BEGIN { printf "%.3g", a / b }')"
done
