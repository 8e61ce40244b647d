#!/usr/bin/env bash
# A load step where Newton's line search finds no Armijo decrease on a fresh
# factorization and the energy cannot tell (docs/model.md, "Rigid modes"):
# a point indenter on a sheet lying free on the ring (Chaieb's shape,
# R_r / R_p = 0.95, h / R_r = 0.0067), whose in-plane translations are
# near-zero modes.  Its first step (eps 0.005) stopped as stalled at a
# residual of 1.15e-8 N (ftol 1e-8 N): every energy change of 40 halvings
# was below the round-off of the energy sum, while the full step lowered
# the residual to 1.4e-9 N.  Now it converges: the residual below ftol,
# and the step certified as the Hessian says (stable 1: positive definite;
# 0: a marginal point), never unknown.
# ctest-labels: slow
# Run by ctest with DCONE_BIN set; by hand:
#   DCONE_BIN=build/dcone bash tests/cli/test_stall.sh
set -euo pipefail

# shellcheck source=lib/harness.sh
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/lib/harness.sh"

# the column of steps.csv named $2 in its last row
last() {
	awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i; next }
	                      { v = $c } END { print v }' "$1"
}

run support=indent indenter_radius=0 R_r=4 R_p=4.2105 h=0.027 q0=0.15 offset_angle=22 \
	eps_max=0.005 steps=1 vtk=off -j 1 -q -o a
check "the step converged: run exits 0 ($err)" [ "$status" -eq 0 ]
check "steps.csv says converged" [ "$(last a/steps.csv converged)" = 1 ]
res=$(last a/steps.csv residual)
check "its residual $res N is below ftol = 1e-8 N" awk -v r="$res" 'BEGIN { exit !(r < 1e-8) }'
# R_p = 4.21 ends inside the ring's contact circle (R_r + ring_lip +
# contact_radius = 4.325 mm): the log says the flat sheet does not reach it
check "the log warns that the flat sheet does not reach the ring's contact circle" \
	grep -q "warning: the flat sheet reaches the circle where it meets the ring's lip" a/log.txt
stable=$(last a/steps.csv stable)
check "it is certified (stable = $stable, 0 or 1)" grep -qx '[01]' <<<"$stable"

echo "$checks checks, $failures failures"
[ "$failures" -eq 0 ]
