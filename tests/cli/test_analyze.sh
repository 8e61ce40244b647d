#!/usr/bin/env bash
# dcone analyze and dcone plot on a small run with a snapshot at every step:
# analyze DIR reproduces the run's observables exactly (the n_w, A_w,
# n_cones, n_narrow, theta_c columns, cones.csv and events.csv), and so does
# analyze --dump on the run's snapshots with the geometry on the command
# line; the run and plot write the figures; bad input is an error, not a
# crash.
set -euo pipefail

: "${DCONE_BIN:?DCONE_BIN must name the dcone program}"
case $DCONE_BIN in /*) ;; *) DCONE_BIN=$PWD/$DCONE_BIN ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
failures=0
checks=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
check() { local what=$1; shift; checks=$((checks + 1)); "$@" || fail "$what"; }

geom=(R_p=8 R_r=5 R_c=3 h=0.05)
# observables' columns of a steps.csv, by name
obs() { awk -F, 'NR==1{for(i=1;i<=NF;i++)c[$i]=i}
	{print $c["step"]","$c["n_w"]","$c["A_w"]","$c["n_cones"]","$c["n_narrow"]","$c["theta_c"]}' "$1"; }

# column $2 of steps.csv $1, by name
col() { awk -F, -v k="$2" 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next} {print $c[k]}' "$1"; }

"$DCONE_BIN" run "${geom[@]}" eps_max=0.16 steps=8 dump_every=1 -j 1 -q -o r >out 2>err ||
	fail "run failed: $(cat err)"
check "the run prints nothing on stderr: $(cat err)" [ ! -s err ]
for f in cones.csv events.csv summary.json figures/force.png figures/energy.png \
         figures/top_height.png figures/top_S_pp.png figures/profiles.png \
         profiles/circ_step_000008.csv profiles/radial_step_000008.csv; do
	check "r/$f exists" [ -s "r/$f" ]
done
check "steps.csv has the observables" grep -q ',n_w,A_w,n_cones,n_narrow,theta_c,seconds$' r/steps.csv
check "cones form in this run" [ "$(wc -l <r/events.csv)" -ge 2 ]
check "summary.json has N_max" grep -q '"N_max":' r/summary.json

"$DCONE_BIN" analyze r >out 2>err || fail "analyze failed: $(cat err)"
check "analyze writes DIR/analysis" [ -s r/analysis/steps.csv ]
check "analyze: same observables" [ "$(obs r/steps.csv)" = "$(obs r/analysis/steps.csv)" ]
check "analyze: same cones.csv" cmp -s r/cones.csv r/analysis/cones.csv
check "analyze: same events.csv" cmp -s r/events.csv r/analysis/events.csv
check "analyze: figures" [ -s r/analysis/figures/top_height.png ]

# cone_touch: its auto value (h/4) given explicitly reproduces the run; a
# larger threshold counts more of the sheet as touching, so every lifted
# arc shrinks, splits or goes: the summed half-angles of each step's arcs
# (cones.csv) cannot grow; one above h (a cone's least lift) is refused, and
# so is a parameter of the run itself
"$DCONE_BIN" analyze r -o t1 cone_touch=0.0125 >out 2>err || fail "analyze cone_touch failed: $(cat err)"
check "analyze cone_touch = h/4: same cones.csv" cmp -s r/cones.csv t1/cones.csv
"$DCONE_BIN" analyze r -o t2 cone_touch=0.05 >out 2>err || fail "analyze cone_touch=h failed: $(cat err)"
arcsum() { awk -F, 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next} {s[$c["step"]] += $c["half_angle"]}
	END {for (k in s) print k, s[k]}' "$1" | sort -n; }
check "analyze cone_touch = h: no step's arcs grow" \
	awk 'NR==FNR {a[$1] = $2; next} ($1 in a) && $2 > a[$1] + 1e-12 {bad = 1} END {exit bad}' \
	<(arcsum r/cones.csv) <(arcsum t2/cones.csv)
status=0
"$DCONE_BIN" analyze r -o t4 cone_touch=1 >out 2>err || status=$?
check "analyze cone_touch = 1 > h exits 2 (got $status)" [ "$status" -eq 2 ]
check "analyze cone_touch = 1 says why: $(cat err)" grep -q "must not exceed h" err
status=0
"$DCONE_BIN" analyze r -o t3 R_p=9 >out 2>err || status=$?
check "analyze DIR R_p=9 exits 2 (got $status)" [ "$status" -eq 2 ]
check "analyze DIR R_p=9 says why: $(cat err)" grep -q "only the analysis parameters" err

"$DCONE_BIN" analyze --dump 'r/snapshots/step_*.dump' "${geom[@]}" -o d >out 2>err ||
	fail "analyze --dump failed: $(cat err)"
check "analyze --dump: same observables" \
	[ "$(obs r/steps.csv | cut -d, -f2-)" = "$(obs d/steps.csv | cut -d, -f2-)" ]
# eps comes from the clamp's height and the force from the positions (the
# model's z forces on the clamped atoms): the steps, counts and new cones of
# the events compare exactly (not eps_unstable, the solver's, column 10)
check "analyze --dump: same events" \
	[ "$(cut -d, -f1,5-9 r/events.csv)" = "$(cut -d, -f1,5-9 d/events.csv)" ]
# close A B COL [FIRST]: column COL of A (from its data row FIRST on) and of
# B agree to 1e-12 relative (or 1e-15 at zero): the same sums over the same
# bonds at the same %.17g positions, so round-off at most
close() { paste -d' ' <(col "$1" "$3" | sed -n "${4:-1},\$p") <(col "$2" "$3") |
	awk '{ d = $1 - $2; if (d < 0) d = -d; s = ($1 < 0 ? -$1 : $1);
	       if (d > 1e-12 * s + 1e-15) { print "row " NR ": " $1 " vs " $2; bad = 1 } }
	     END { exit bad }'; }
check "analyze --dump: the clamp force from the positions is the run's" close r/steps.csv d/steps.csv force
check "analyze --dump: eps from the clamp's height" close r/steps.csv d/steps.csv eps

# --data: the reference lattice from a LAMMPS data file (export-lammps's
# flat sheet), so the dumps need not start with the flat sheet
"$DCONE_BIN" export-lammps "${geom[@]}" eps_max=0.16 steps=8 -o lmp >out 2>err ||
	fail "export-lammps failed: $(cat err)"
"$DCONE_BIN" analyze --dump 'r/snapshots/step_00000[2-8].dump' --data lmp/data.dcone \
	"${geom[@]}" -o dd >out 2>err || fail "analyze --dump --data failed: $(cat err)"
check "analyze --dump --data: the observables of steps 2-8" \
	[ "$(obs r/steps.csv | sed -n '4,$p' | cut -d, -f2-)" = "$(obs dd/steps.csv | sed -n '2,$p' | cut -d, -f2-)" ]
check "analyze --dump --data: the forces of steps 2-8" close r/steps.csv dd/steps.csv force 3

rm -f r/figures/*.png
"$DCONE_BIN" plot r >out 2>err || fail "plot failed: $(cat err)"
check "plot redraws the figures" [ -s r/figures/force.png ] && [ -s r/figures/profiles.png ]

status=0
"$DCONE_BIN" analyze nonexistent >out 2>err || status=$?
check "analyze of a missing directory exits 1 (got $status)" [ "$status" -eq 1 ]
check "and says why: $(cat err)" grep -q '^dcone analyze: .*nonexistent' err
status=0
"$DCONE_BIN" analyze --dump 'r/snapshots/step_*.dump' R_p=9 R_r=5 R_c=3 h=0.05 -o bad >out 2>err || status=$?
check "analyze --dump of another sheet exits 1 (got $status)" [ "$status" -eq 1 ]

if [ "$failures" -ne 0 ]; then
	echo "test_analyze: $failures of $checks checks failed" >&2
	exit 1
fi
echo "test_analyze: all $checks checks passed"
