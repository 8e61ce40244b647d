#!/usr/bin/env bash
# The supports' d-cone limits converge at every step on a small sheet
# (R_p = 10, R_r = 6.5, h = 0.102, q0 = 1, in mm; a few seconds each):
# the clamp of one particle (R_c = 0: the sheet's soft rotation about it,
# turned exactly along Newton's steps, docs/model.md "Rigid modes") and
# support = indent with a point indenter; their summary.json has theta_c;
# indent refuses an R_c other than 0, and protocol = damped; export-lammps
# writes its deck (fix indent, point and sphere).
# Run by ctest with DCONE_BIN and DCONE_SOURCE_DIR set; by hand:
#   DCONE_BIN=build/dcone DCONE_SOURCE_DIR=. bash tests/cli/test_supports.sh
set -euo pipefail

DCONE_SOURCE_DIR=${DCONE_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}
# shellcheck source=lib/harness.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.sh"

small=(R_p=10 R_r=6.5 h=0.102 q0=1 eps_max=0.25 steps=5 dump_every=0 vtk=off -j 1 -q)

# every row of DIR/steps.csv converged (its column 'converged' is 1)
all_converged() {
	awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "converged") c = i; next }
	         $c != 1 { bad = 1 } END { exit bad || !c }' "$1/steps.csv"
}

for case in "clamp R_c=0" "indent support=indent"; do
	set -- $case
	name=$1
	shift
	run "${small[@]}" "$@" -o "$name"
	check "$name: exit 0 ($err)" [ "$status" -eq 0 ]
	check "$name: 6 rows" [ "$(wc -l <"$name/steps.csv")" -eq 7 ]
	check "$name: every step converged" all_converged "$name"
	check "$name: summary.json has theta_c" grep -q '"theta_c":[[:space:]]*[0-9]' "$name/summary.json"
	check "$name: no gauge did work" bash -c "! grep -q 'gauge.*did work' '$name/log.txt'"
done
check "indent: the force is the indenter's, positive at the last step" \
	awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "force") c = i; next }
	         { f = $c } END { exit !(f > 0) }' indent/steps.csv

run "${small[@]}" support=indent R_c=2 -o bad
check "indent with R_c = 2 is refused" [ "$status" -ne 0 ]
check "the refusal names R_c: $err" grep -q 'R_c = 2 must be 0 for support = indent' <<<"$err"
run "${small[@]}" support=indent protocol=damped -o bad2
check "indent with protocol = damped is refused" [ "$status" -ne 0 ]
check "the refusal says why: $err" grep -q 'does not move an indenter' <<<"$err"

for r in 0 2; do
	out=$("$DCONE_BIN" export-lammps "${small[@]:0:5}" support=indent indenter_radius=$r \
	      -o lmp$r 2>&1) && st=0 || st=$?
	check "export-lammps of support = indent, indenter_radius = $r, exits 0: $out" [ "$st" -eq 0 ]
	check "its deck has the indenter's fix indent and no held group" \
		bash -c "grep -q '^fix             indent .* indent ' lmp$r/in.dcone &&
		         ! grep -q '^group           indent' lmp$r/in.dcone"
done
check "the point's fix indent is a plane on the centre particle" \
	grep -q '^fix             indent centre indent .* plane z v_d lo' lmp0/in.dcone
check "the sphere's fix indent is centred at d - R" \
	grep -q '^fix             indent all indent .* sphere 0.0 0.0 v_zc' lmp2/in.dcone

echo "$checks checks, $failures failures"
[ "$failures" -eq 0 ]
