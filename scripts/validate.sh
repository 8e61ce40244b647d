#!/usr/bin/env bash
# make validate: the long physics validations (docs/validation.md), each a
# run of dcone itself whose observables are compared with the paper's and
# with independent checks.  Prints every figure it compares; exits 1 if a
# check with a stated bound fails.  Not part of make test: it takes about
# 30-60 min on 2 cores (VALIDATE_QUICK=1: the default case only).
#
#   1. the default case (the paper's Fig. 3 geometry, dcone run's defaults):
#      checks: every step converged and stable at the end; the independent
#      Eq. 1 evaluation of every snapshot (test_eq1_snapshots with
#      DCONE_EQ1_RUNDIR): energies and residual forces as steps.csv says;
#      compared with the paper (reported, not failures): n_w within one of
#      its 6, N_max = 4, the cones one at a time; ParaView (pvbatch or
#      pvpython, under xvfb-run without a display) renders the last
#      vtk/step_NNNNNN.vtu to $VALIDATE_DIR/default.png, which must show
#      the sheet (scripts/render_vtu.py: 5 % of the pixels, 16 colours)
#   2. F_c against the gap R_r - R_c at R_p = 63.5, h = 0.127 mm
#      (examples/fc_vs_gap_bend.ini: Eq. 1 and 0.19245 x Eq. 1 bending):
#      dcone sweep, then dcone fit --relation fc_gap --relation nw_ratio on
#      each bending constant's rows, beside the paper's slopes (-2.08 for
#      F_c; 1/2 the guide line of n_w): reported, not pass/fail checks,
#      docs/validation.md discusses the differences
#
#   1b. with VALIDATE_KERNELS=1, the default case again under another
#      OpenBLAS kernel (OPENBLAS_CORETYPE=$VALIDATE_KERNEL, default
#      Prescott, the plain SSE3 one; about 5 min more): check that the cone
#      events (step, eps, count) and n_w are the first run's
#      (scripts/compare_runs.py; docs/validation.md, "Same physics on every
#      BLAS kernel")
#   3. with VALIDATE_STUDIES=1, the paper's other studies from examples/
#      (docs/validation.md reports them; about 3.5 h more on 2 cores, of which
#      the Figs. 6c-9c plans 1.5 h at load 1-14): F_c
#      against h (fc_vs_h.ini then fc_vs_h_fine.ini), the clamp varied
#      (thetac_vs_rc.ini: theta_c against 1 - R_c/R_r, F_c against the gap),
#      theta_c against eps (thetac_vs_eps.ini), n_w against R_r/(R_p - R_r)
#      (nw_vs_ratio.ini), F_c against R_p - R_c (fc_vs_rp.ini, fc_vs_rp_far.ini), n_w against
#      R_c/R_r (nw_vs_rc.ini) and against h (nw_vs_h.ini, each sheet's rows),
#      N_max and theta_c against h (nmax_vs_h.ini), the classic d-cone
#      (dcone_liang_witten.ini, dcone_chaieb.ini, dcone_supports.ini,
#      dcone_supports_9a.ini, dcone_thickness.ini, dcone_fig9b.ini): each dcone sweep +
#      dcone fit, the fits printed beside the paper's slopes (reported, not
#      pass/fail)
#
# Environment: DCONE_BIN, DCONE_BUILD_DIR (set by make validate);
# VALIDATE_DIR (default runs/validate; reruns resume), VALIDATE_JOBS
# (sweep points at once, default 2), VALIDATE_QUICK=1, VALIDATE_STUDIES=1,
# VALIDATE_KERNELS=1 and VALIDATE_KERNEL (default Prescott).
set -euo pipefail

# shellcheck source=scripts/lib.sh
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
[ -x "$build/test_eq1_snapshots" ] || die "no $build/test_eq1_snapshots (run make build)"
out=${VALIDATE_DIR:-$src/runs/validate}
jobs=${VALIDATE_JOBS:-2}
mkdir -p "$out"
ncores=$(nproc --all)
export OMP_NUM_THREADS=1

failures=0
check() { # WHAT OK(0/1) DETAIL: a bound the physics or the numerics set
	if [ "$2" = 1 ]; then echo "  ok    $1: $3"; else echo "  FAIL  $1: $3"; failures=$((failures + 1)); fi
}
compare() { # WHAT SAME(0/1) DETAIL: against the paper's number, reported (not a failure)
	if [ "$2" = 1 ]; then echo "  same  $1: $3"; else echo "  DIFF  $1: $3"; fi
}
rows_where() { # SWEEP_CSV KEY VALUE OUT_DIR: OUT_DIR/sweep.csv with the rows whose KEY is VALUE
	mkdir -p "$4"
	awk -F, -v k="$2" -v v="$3" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print; next } $c[k] == v' "$1" >"$4/sweep.csv"
}
jget() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); v=d
for k in sys.argv[2].split('.'): v=v[k] if v is not None else None
print('null' if v is None else v)" "$1" "$2"; }

echo "== validate: $("$dcone" version 2>/dev/null | head -1), $ncores cores, load $(cut -d' ' -f1-3 /proc/loadavg), into $out"

# ---- 1. the default case ------------------------------------------------------
echo
echo "== 1. the default case: dcone run -o $out/default (resumed if interrupted)"
t0=$(date +%s)
if [ -f "$out/default/checkpoint.bin" ] && [ ! -f "$out/default/summary.json" ]; then
	"$dcone" run --resume -o "$out/default" -q || true
elif [ ! -f "$out/default/summary.json" ]; then
	"$dcone" run -o "$out/default" --force -q || true
fi
echo "  wall $(($(date +%s) - t0)) s"
s=$out/default/summary.json
[ -f "$s" ] || die "$s was not written"
conv=$(jget "$s" all_converged) unst=$(jget "$s" unstable_steps)
nw=$(jget "$s" n_w) nmax=$(jget "$s" N_max) ev=$(jget "$s" n_events)
check "every step converged" "$([ "$conv" = True ] && echo 1 || echo 0)" "all_converged = $conv, $(jget "$s" converged_steps) of $(jget "$s" steps) steps"
check "every final Hessian positive definite" "$([ "$unst" = 0 ] && echo 1 || echo 0)" "unstable_steps = $unst"
compare "n_w within one of the paper's 6" "$(awk -v n="$nw" 'BEGIN { print (n >= 5 && n <= 7) ? 1 : 0 }')" "n_w = $nw at the onset of cones (eps_w $(jget "$s" eps_w))"
compare "N_max = 4 (the paper's)" "$([ "$nmax" = 4 ] && echo 1 || echo 0)" "N_max = $nmax, narrow sectors at most $(jget "$s" n_narrow_max), cones at the end $(jget "$s" n_cones_end) (docs/validation.md: 4- and 5-cone states coexist beyond eps 0.48)"
one=$(awk -F, 'NR > 1 && $7 != 1 { bad = 1 } END { print bad ? 0 : 1 }' "$out/default/events.csv")
compare "cones one at a time (the paper's sequence)" "$one" "$(awk -F, 'NR > 1 { printf "%s%d at eps %.3g", (NR > 2 ? ", " : ""), $6, $2 }' "$out/default/events.csv")"
echo "  F_c = $(jget "$s" F_c) N at eps_c = $(jget "$s" eps_c); theta_c first $(jget "$s" theta_c_first) rad, at the end $(jget "$s" theta_c) rad"
if DCONE_EQ1_RUNDIR=$out/default "$build/test_eq1_snapshots" >"$out/eq1.txt" 2>&1; then
	check "independent Eq. 1 on every snapshot" 1 "$(grep -m2 -E 'relative|N' "$out/eq1.txt" | tr '\n' ' ' | cut -c1-240)"
else
	check "independent Eq. 1 on every snapshot" 0 "see $out/eq1.txt"
fi

# ParaView renders the default run's last VTK file (docs/output.md, "VTK files")
last_vtu=$(ls "$out/default/vtk"/step_*.vtu 2>/dev/null | tail -1 || true)
pv=$(command -v pvbatch || command -v pvpython || true)
if [ -z "$last_vtu" ]; then
	check "ParaView renders the last VTK file" 0 "no $out/default/vtk/step_*.vtu (vtk = off?)"
elif [ -z "$pv" ]; then
	check "ParaView renders the last VTK file" 0 "no pvbatch or pvpython: scripts/install-deps.sh --paraview"
else
	render() {
		if [ -n "${DISPLAY:-}" ]; then "$pv" "$src/scripts/render_vtu.py" "$last_vtu" "$out/default.png"
		else xvfb-run -a -s "-screen 0 1280x1024x24" "$pv" "$src/scripts/render_vtu.py" "$last_vtu" "$out/default.png"; fi
	}
	# once more if the first try fails: Xvfb can be slow to accept its first client
	ok=0
	for try in 1 2; do
		if render >"$out/render.txt" 2>&1; then ok=1; break; fi
	done
	check "ParaView ($(basename "$pv")) renders the last VTK file to a PNG" "$ok" \
		"$(grep -m1 'pixels' "$out/render.txt" || echo "see $out/render.txt")"
fi

if [ "${VALIDATE_KERNELS:-0}" = 1 ]; then
	kern=${VALIDATE_KERNEL:-Prescott}
	echo
	echo "== 1b. the default case under OPENBLAS_CORETYPE=$kern (the first: ${OPENBLAS_CORETYPE:-unset, the kernel OpenBLAS picks for this CPU})"
	[ "${OPENBLAS_CORETYPE:-}" != "$kern" ] || echo "  note: that is the first run's kernel too; set VALIDATE_KERNEL to another"
	t0=$(date +%s)
	OPENBLAS_CORETYPE=$kern "$dcone" run -o "$out/default-$kern" --force -q || true
	echo "  wall $(($(date +%s) - t0)) s"
	same=1
	python3 "$src/scripts/compare_runs.py" "$out/default" "$out/default-$kern" >"$out/kernels.txt" 2>&1 || same=0
	sed 's/^/  /' "$out/kernels.txt"
	check "the same cone events and n_w under $kern" "$same" "see above ($out/kernels.txt)"
fi

if [ "${VALIDATE_QUICK:-0}" = 1 ]; then
	echo
	echo "== VALIDATE_QUICK=1: the sweeps are not run"
	[ "$failures" = 0 ] || { echo "validate: $failures check(s) failed"; exit 1; }
	echo "validate: every check passed"
	exit 0
fi

# ---- 2. F_c against the gap ------------------------------------------------------
echo
echo "== 2. F_c against R_r - R_c (examples/fc_vs_gap_bend.ini, -j $jobs)"
t0=$(date +%s)
"$dcone" sweep "$src/examples/fc_vs_gap_bend.ini" -o "$out/fc_vs_gap_bend" -j "$jobs" -q || true
echo "  wall $(($(date +%s) - t0)) s"
sw=$out/fc_vs_gap_bend/sweep.csv
[ -f "$sw" ] || die "$sw was not written"
echo "  status: $(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } { n[$c["status"]]++ } END { for (k in n) printf "%s %d  ", k, n[k] }' "$sw")"
# one fit per bending constant: a sweep directory of its rows each
for bf in 1 0.19245; do
	d=$out/fc_vs_gap_bend-bend_factor=$bf
	rows_where "$sw" bend_factor "$bf" "$d"
	"$dcone" fit "$d" --relation fc_gap --relation nw_ratio >"$d/fit.txt" 2>&1 || true
	echo "  bend_factor = $bf, dcone fit:"
	sed 's/^/    /' "$d/fit.txt"
	awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
		{ printf "    R_r %-5s gap %-6.4g F_c %-10.4g eps_c %-6.4g n_w %-3s N_max %s\n", $c["R_r"], $c["R_r"] - $c["R_c"], $c["F_c"], $c["eps_c"], $c["n_w"], $c["N_max"] }' "$d/sweep.csv" 2>/dev/null || true
done
echo "  the paper: F_c against the gap, slope -2.08 in its simulations (-1.93 in experiments);"
echo "  n_w against R_r/(R_p - R_r): its Fig. 5a's guide line has slope 1/2"

# ---- 3. the other studies (VALIDATE_STUDIES=1) -----------------------------------
if [ "${VALIDATE_STUDIES:-0}" = 1 ]; then
	# sweep PLAN: the sweep into $out/PLAN
	sweep() {
		echo
		echo "== 3. examples/$1.ini (-j $jobs)"
		t0=$(date +%s)
		"$dcone" sweep "$src/examples/$1.ini" -o "$out/$1" -j "$jobs" -q || true
		echo "  wall $(($(date +%s) - t0)) s"
	}
	# fit DIR FIT-ARGUMENTS...: dcone fit, its output indented
	fit() {
		local d=$1
		shift
		"$dcone" fit "$d" "$@" 2>&1 | sed 's/^/  /' || true
	}
	# study PLAN RELATION...: the sweep, then the built-in relations' fits
	study() {
		local plan=$1
		shift
		local rels=()
		for r in "$@"; do rels+=(--relation "$r"); done
		sweep "$plan"
		fit "$out/$plan" "${rels[@]}"
	}
	study fc_vs_h fc_h
	study fc_vs_h_fine fc_h fc_collapse
	study thetac_vs_rc thetac_rc fc_gap
	study thetac_vs_eps thetac_eps
	study nw_vs_ratio nw_ratio
	echo "  the paper: F_c ~ h^3.23 (simulations; 3 in the collapse), theta_c/1.21 ~ 1 - R_c/R_r,"
	echo "  theta_c constant in eps away from the d-cone limit, n_w ~ (R_r/(R_p - R_r))^(1/2)"
	# the relations of these plans are not built in: x and y from sweep.csv's columns
	sweep fc_vs_rp
	fit "$out/fc_vs_rp" --x "R_p - R_c" --y F_c --name fc_rp --expect 0.67
	# the widest sheet has no cone by fc_vs_rp.ini's eps_max: its row from fc_vs_rp_far.ini
	# joins the others (a row without F_c is left out of a fit)
	sweep fc_vs_rp_far
	mkdir -p "$out/fc_vs_rp_all"
	{ cat "$out/fc_vs_rp/sweep.csv"; tail -n +2 "$out/fc_vs_rp_far/sweep.csv"; } >"$out/fc_vs_rp_all/sweep.csv"
	echo "  with fc_vs_rp_far.ini's row:"
	fit "$out/fc_vs_rp_all" --x "R_p - R_c" --y F_c --name fc_rp --expect 0.67
	echo "  the paper (Fig. 7c): F_c ~ (R_p - R_c)^0.67 (simulations), ^1.30 (experiments)"
	sweep nw_vs_rc
	fit "$out/nw_vs_rc" --x "R_c/R_r" --y n_w --name nw_rc --expect 0
	echo "  the paper (Fig. 8b): n_w relatively insensitive to R_c"
	sweep nw_vs_h
	for rp in 50 37.5; do
		rows_where "$out/nw_vs_h/sweep.csv" R_p "$rp" "$out/nw_vs_h-R_p=$rp"
		echo "  R_p = $rp:"
		fit "$out/nw_vs_h-R_p=$rp" --x h --y n_w --name nw_h --expect 0
	done
	echo "  the paper (Fig. 8c): n_w grows as h falls, more so for thin sheets"
	sweep nmax_vs_h
	fit "$out/nmax_vs_h" --x h --y N_max --name nmax_h --expect 0 --no-figures
	fit "$out/nmax_vs_h" --x h --y theta_c --name thetac_h --expect 0
	echo "  the paper (Figs. 6c, 9c): N_max falls as h grows; theta_c much less dependent on h (max 0.66 rad)"
	# the classic d-cone (docs/validation.md, "The classic d-cone"): theta_c
	# under the single-grain clamp and the indenters, against eps
	study dcone_liang_witten thetac_eps
	sweep dcone_chaieb
	sweep dcone_supports
	sweep dcone_supports_9a
	# the approach to the ideal d-cone: theta_c at eps_max against
	# (h/R_r)^(1/3), its value at h -> 0 with its interval
	study dcone_thickness thetac_h0
	# Fig. 9b: theta_c/1.21 against 1 - R_r/R_p, clamp and indenter apart
	sweep dcone_fig9b
	for s in clamp indent; do
		rows_where "$out/dcone_fig9b/sweep.csv" support "$s" "$out/dcone_fig9b-$s"
		echo "  support = $s:"
		fit "$out/dcone_fig9b-$s" --relation thetac_rp
	done
	echo "  the literature: theta_c ~ 1.105 rad (Liang & Witten's lattice), 0.96 +- 0.04 (Chaieb et al.),"
	echo "  1.21 (the ideal d-cone, Cerda & Mahadevan)"
fi

echo
[ "$failures" = 0 ] || { echo "validate: $failures check(s) failed"; exit 1; }
echo "validate: every check passed"
