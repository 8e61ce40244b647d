#!/usr/bin/env bash
# support = pin through the program: a small quasi-static run converges at
# every step, and every output that says which particles are held reads the
# support's mask, not the lattice's clamped disk: the snapshots' type
# column, params.json's n_fixed and n_clamped, the log, the VTU files (when
# python3 has meshio), the LAMMPS data file and deck (the group named pin);
# under protocol = damped the support places the pinned particles at every
# MD step (in plane where they started, at the row's d); the figures are
# drawn; support = pin with R_c = 0 is refused naming R_c and its value.
# Run by ctest with DCONE_BIN set; by hand:
#   DCONE_BIN=build/dcone bash tests/cli/test_pin.sh
set -euo pipefail

# shellcheck source=lib/harness.sh
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/lib/harness.sh"

# the column of steps.csv named $2, one value per row
column() {
	awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i; next }
	                      { print $c }' "$1"
}
# type-2 rows of a dump: id x y z
held() { awk 'NR > 9 && $2 == 2 { print $1, $3, $4, $5 }' "$1"; }
# a key of params.json
json_key() { sed -n "s/^[[:space:]]*\"$2\":[[:space:]]*\([0-9]*\),*$/\1/p" "$1"; }

tiny=(support=pin R_p=6 R_r=4 R_c=2 h=0.05 eps_max=0.05 steps=5 dump_every=5)
run "${tiny[@]}" -j 1 -q -o a
check "run support=pin exits 0 ($err)" [ "$status" -eq 0 ]
check "every step converged" [ "$(column a/steps.csv converged | sort -u)" = 1 ]
check "the force grows with the load" \
	awk -F, 'NR > 2 && $4 <= prev { exit 1 } NR > 1 { prev = $4 }' a/steps.csv
n_fixed=$(json_key a/params.json n_fixed)
check "params.json: n_fixed ($n_fixed) > 0" [ "${n_fixed:-0}" -gt 0 ]
check "params.json: n_clamped = n_fixed" [ "$(json_key a/params.json n_clamped)" = "$n_fixed" ]
check "the snapshot's type-2 particles are the support's" \
	[ "$(held a/snapshots/step_000005.dump | wc -l)" = "$n_fixed" ]
check "the log names the pinned particles" grep -q "triplets, $n_fixed pinned\$" a/log.txt
check "the 3-D view is drawn" [ -s a/figures/sheet3d.png ]
for cand in ${PYTHON:-} /usr/bin/python3 python3; do
	if command -v "$cand" >/dev/null && "$cand" -c 'import meshio, numpy' 2>/dev/null; then
		check "the VTU files' types are the dumps'" \
			"$cand" "$here/lib/vtu_check.py" a
		break
	fi
done

status=0
"$DCONE_BIN" export-lammps "${tiny[@]}" -o lmp >"$tmp/out" 2>"$tmp/err" || status=$?
check "export-lammps support=pin exits 0 ($(<"$tmp/err"))" [ "$status" -eq 0 ]
check "data.dcone: the type-2 atoms are the pinned particles" \
	[ "$(awk '/^Atoms/ { on = 1; next } /^Bonds/ { on = 0 } on && NF == 6 && $3 == 2' \
		lmp/data.dcone | wc -l)" = "$n_fixed" ]
check "in.dcone: the group of the pinned atoms" grep -q '^group  *pin type 2$' lmp/in.dcone
check "in.dcone: the reaction on them" grep -q '^variable  *F equal -c_fpin$' lmp/in.dcone

# damped: the pinned particles stay where they started in plane and are at
# the row's d at the last step
run support=pin protocol=damped R_p=12 R_r=8 R_c=2 h=0.2 eps_max=0.02 steps=2 dump_every=1 \
	-j 1 -q -o md
check "run support=pin protocol=damped exits 0 ($err)" [ "$status" -eq 0 ]
d=$(column md/steps.csv d | tail -n 1)
check "damped: the pinned particles keep x and y" \
	[ "$(held md/snapshots/step_000000.dump | cut -d' ' -f1-3)" = \
	  "$(held md/snapshots/step_000002.dump | cut -d' ' -f1-3)" ]
check "damped: the pinned particles are at the last row's d = $d" \
	[ "$(held md/snapshots/step_000002.dump | cut -d' ' -f4 | sort -u)" = "$d" ]

run support=pin R_c=0 -o bad
check "support=pin R_c=0 is refused (status $status)" [ "$status" -eq 2 ]
check "the message names R_c and its value: $err" grep -q 'R_c = 0 must exceed' <<<"$err"
check "and no run directory is made" [ ! -e bad ]

echo "$checks checks, $failures failures"
[ "$failures" -eq 0 ]
