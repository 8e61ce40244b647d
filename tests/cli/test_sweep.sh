#!/usr/bin/env bash
# dcone sweep end to end on tiny sheets: a sweep of four points, one of
# which cannot run (R_r > R_p) and one that does not converge (max_iter =
# 1 with on_fail = stop), run on two processes; the failing points are
# recorded and the others done.  The same sweep stopped with SIGTERM, then
# restarted and its parent killed with SIGKILL, then restarted again, ends
# with the same sweep.csv (every column but wall_seconds) and the same
# steps.csv in every point as the uninterrupted one, and points were
# resumed, not rerun.  --collect rebuilds the same table.  Two sweeps
# started at once on one new directory share it, and a point another
# process holds is put off.  Bad plans and a
# changed plan exit 2 with one line naming file:line, key and value, and
# write nothing.  Every plan in examples/ passes --list.
# Run by ctest with DCONE_BIN set; by hand:
#   DCONE_BIN=build/dcone bash tests/cli/test_sweep.sh
set -euo pipefail

# shellcheck source=lib/harness.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.sh"

# sweep.csv without its last column (wall_seconds, the only one that
# differs from run to run)
table() { sed 's/,[^,]*$//' "$1/sweep.csv"; }
# the column named $2 of row $3 (point number) of sweep.csv in $1
column() {
	awk -F, -v name="$2" -v row="$3" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i }
	                                  NR == row + 2 { print $c }' "$1/sweep.csv"
}

cat >plan.ini <<'EOF'
; four tiny points: two run, one cannot (R_r > R_p), one does not converge
[base]
R_p = 6
R_c = 2
h = 0.05
eps_max = 0.06
on_fail = stop
[zip]
R_r = 4, 4.4, 7, 4.2
steps = 3, 60, 6, 6
max_iter = 50, 50, 50, 1
EOF

# ---- the uninterrupted sweep -----------------------------------------------------
sweep plan.ini -o ref -j 2 -q
check "a sweep with a failed point exits 1 (got $status: $err)" [ "$status" -eq 1 ]
check "it says which point failed and why: $err" \
	grep -q "^dcone sweep: point 2 failed: R_r = 7 must be smaller than R_p = 6 (R_r from plan.ini line 9, R_p from plan.ini line 3)$" "$tmp/err"
check "it says which point did not converge: $err" \
	grep -q "^dcone sweep: point 3 not-converged: stopped after step 1 because on_fail = stop$" "$tmp/err"
check "counts on stdout: $out" grep -q '^points  *4: 2 done, 1 not converged, 1 failed, 0 pending$' "$tmp/out"
for f in plan.ini points.csv sweep.csv p0000/steps.csv p0001/summary.json p0002/point.json; do
	check "ref/$f exists" [ -s "ref/$f" ]
done
check "ref/plan.ini is the plan, byte for byte" cmp -s plan.ini ref/plan.ini
check "points.csv lists the points" [ "$(cat ref/points.csv)" = "$(printf 'point,dir,R_r,steps,max_iter\n0,p0000,4,3,50\n1,p0001,4.4,60,50\n2,p0002,7,6,50\n3,p0003,4.2,6,1')" ]
check "sweep.csv has a header and 4 rows" [ "$(wc -l <ref/sweep.csv)" -eq 5 ]
check "sweep.csv header" grep -q '^point,dir,R_p,R_r,R_c,h,E,steps,max_iter,status,F_c,eps_c,F_c_step,n_w,.*,N_max,.*,theta_c,.*,steps,converged_steps,.*,message,wall_seconds$' ref/sweep.csv
for k in 0 1; do
	n=$((k == 0 ? 4 : 61))
	check "point $k done" [ "$(column ref status $k)" = done ]
	check "point $k: $n steps" [ "$(column ref steps $k)" = $n ]
	check "point $k is an ordinary run directory" [ "$(wc -l <"ref/p000$k/steps.csv")" -eq $((n + 1)) ]
done
check "point 2 failed" [ "$(column ref status 2)" = failed ]
check "point 2: its message in the table" grep -q '^2,p0002,.*,failed,.*,"R_r = 7 must be smaller than R_p = 6 (R_r from plan.ini line 9, R_p from plan.ini line 3)",$' ref/sweep.csv
check "point 3 did not converge" [ "$(column ref status 3)" = not-converged ]
check "point 3 stopped at step 1" [ "$(column ref steps 3)" = 2 ]
check "the radii are the points'" [ "$(column ref R_r 1)" = 4.4 ]
check "point 1's N_max is summary.json's" grep -q "\"N_max\":[[:space:]]*$(column ref N_max 1)," ref/p0001/summary.json
check "point 1's F_c is summary.json's" [ "$(sed -n 's/^[[:space:]]*"F_c":[[:space:]]*\([^,]*\),$/\1/p' ref/p0001/summary.json | sed 's/null/nan/')" = "$(column ref F_c 1)" ]

# --collect rebuilds the same table
cp ref/sweep.csv "$tmp/ref.csv"
sweep --collect ref
check "--collect exits 0 ($err)" [ "$status" -eq 0 ]
check "--collect gives the same sweep.csv" cmp -s "$tmp/ref.csv" ref/sweep.csv

# dcone fit on it: two done rows are too few for any relation of the table,
# and the per-point one (theta_c against eps) finds no cone in either done
# point's steps: every relation of the table (--list) but the per-point one,
# and the two points' fits, each say why
status=0
"$DCONE_BIN" fit ref >"$tmp/out" 2>"$tmp/err" || status=$?
check "dcone fit exits 0 ($(cat "$tmp/err"))" [ "$status" -eq 0 ]
nrel=$("$DCONE_BIN" fit --list | grep -c '^[a-z0-9_]* *y = ')
check "the table lists its relations ($nrel)" [ "$nrel" -ge 7 ]
check "every relation is skipped with its reason: $(cat "$tmp/out")" [ "$(grep -c ' skipped: .*needs 3$\| skipped: .* holds it fixed$' "$tmp/out")" -eq $((nrel - 1 + 2)) ]
check "the per-point fits are named by point: $(cat "$tmp/out")" \
	[ "$(grep -c '^thetac_eps-p000[01] .*skipped' "$tmp/out")" -eq 2 ]
check "no figures are announced: $(cat "$tmp/out")" grep -q 'fits.json$' "$tmp/out"
check "fits.json is written" grep -q '"skipped":' ref/fits.json
check "no figure without a fit" [ ! -e ref/fits ]
status=0
"$DCONE_BIN" fit ref --x 'R_q' --y F_c >"$tmp/out" 2>"$tmp/err" || status=$?
check "dcone fit with an unknown column exits 2 (got $status)" [ "$status" -eq 2 ]
check "and names it: $(cat "$tmp/err")" grep -q "unknown name 'R_q'" "$tmp/err"
status=0
"$DCONE_BIN" fit plan.ini.d >"$tmp/out" 2>"$tmp/err" || status=$?
check "dcone fit without a sweep.csv exits 2 (got $status)" [ "$status" -eq 2 ]

# run again: every point has ended, nothing runs
before=$(stat -c %Y ref/p0000/steps.csv)
sweep plan.ini -o ref -j 2 -q
check "an ended sweep run again exits 1 (the failed point stays failed)" [ "$status" -eq 1 ]
check "and reruns nothing" [ "$(stat -c %Y ref/p0000/steps.csv)" = "$before" ]
check "and keeps the table" [ "$(table ref)" = "$(sed 's/,[^,]*$//' "$tmp/ref.csv")" ]

# ---- interrupted: SIGTERM, then SIGKILL of the sweep itself ------------------------
# point 0 (3 steps) has ended and point 1 (60 steps, so that it is still running when the restarted sweep is killed below) is midway
midway='[ -f b/p0000/point.json ] && [ -f b/p0001/checkpoint.bin ] && [ ! -f b/p0001/point.json ]'

"$DCONE_BIN" sweep plan.ini -o b -j 2 -q >"$tmp/out" 2>"$tmp/err" &
pid=$!
pids+=("$pid")
wait_for "$midway" || fail "the sweep never got midway"
kill -s TERM "$pid"
status=0
wait "$pid" || status=$?
check "SIGTERM: exit 143 (got $status: $(cat "$tmp/err"))" [ "$status" -eq 143 ]
check "SIGTERM: says how to resume" grep -q 'interrupted; run the same command again to resume' "$tmp/err"
check "SIGTERM: point 1 is pending" [ "$(column b status 1)" = pending ]

# restart, and kill the sweep (not its points) with SIGKILL once a point has
# committed a step in this session
stamp=$(stat -c '%i %Y.%y' b/p0001/checkpoint.bin)
"$DCONE_BIN" sweep plan.ini -o b -j 2 -q >"$tmp/out" 2>"$tmp/err" &
pid=$!
pids+=("$pid")
wait_for '[ "$(stat -c "%i %Y.%y" b/p0001/checkpoint.bin)" != "$stamp" ]' ||
	fail "the restarted sweep never committed a step of point 1"
check "point 1 was still running when the sweep was killed" [ ! -f b/p0001/point.json ]
kill -s KILL "$pid"
wait "$pid" 2>/dev/null || true
# its points finish their step (they were sent SIGTERM when it died); the
# next sweep waits for their locks
sweep plan.ini -o b -j 2 -q
check "restarted sweep exits 1 as the uninterrupted one ($status: $err)" [ "$status" -eq 1 ]
check "resumed sweep.csv = uninterrupted sweep.csv (all columns but wall_seconds)" [ "$(table ref)" = "$(table b)" ]
[ "$(table ref)" = "$(table b)" ] || diff <(table ref) <(table b) >&2 || true
for k in 0 1 3; do
	check "point $k: resumed steps.csv = uninterrupted one" [ "$(physics ref/p000$k/steps.csv)" = "$(physics b/p000$k/steps.csv)" ]
	[ "$(physics ref/p000$k/steps.csv)" = "$(physics b/p000$k/steps.csv)" ] ||
		diff <(physics ref/p000$k/steps.csv) <(physics b/p000$k/steps.csv) >&2 || true
done
check "point 1 was resumed, not rerun" grep -q 'resuming .*/b/p0001 at step' b/p0001/log.txt
check "a point's run counts the sweep's files as none of the user's" [ -z "$(grep -l 'that dcone did not write' b/p000*/log.txt)" ]
checks=$((checks + 1))
n_new=$(cat b/p000[013]/log.txt | grep -c 'new run in')
[ "$n_new" -eq 3 ] || fail "every point started once ($n_new new runs in the logs, expected 3)"

# ---- two sweeps started at once on one new directory ------------------------------
# the one that takes DIR/sweep.lock first writes the plan, the other finds
# it and joins the sweep: both end with the whole table, and each point ran
# once (its lock).  Six rounds: the old tree refused the second with
# "holds no sweep" in about two rounds of three (13 of 20).
cat >twin.ini <<'EOF'
[base]
R_p = 6
R_c = 2
h = 0.05
eps_max = 0.04
steps = 2
[sweep]
R_r = 4, 7
EOF
sweep twin.ini -o twin_ref -q
check "the twins' reference: exit 1 for its failed point ($status: $err)" [ "$status" -eq 1 ]
for ((r = 0; r < 6; r++)); do
	d=twin$r
	"$DCONE_BIN" sweep twin.ini -o "$d" -q >"$tmp/out1" 2>"$tmp/err1" &
	p1=$!
	"$DCONE_BIN" sweep twin.ini -o "$d" -q >"$tmp/out2" 2>"$tmp/err2" &
	p2=$!
	pids+=("$p1" "$p2")
	s1=0 s2=0
	wait "$p1" || s1=$?
	wait "$p2" || s2=$?
	check "round $r: both exit 1, for the failed point ($s1: $(cat "$tmp/err1"); $s2: $(cat "$tmp/err2"))" \
		[ "$s1:$s2" = 1:1 ]
	check "round $r: both count every point ended: $(cat "$tmp/out1" "$tmp/out2")" \
		[ "$(cat "$tmp/out1" "$tmp/out2" | grep -c '^points  *2: 1 done, 0 not converged, 1 failed, 0 pending$')" -eq 2 ]
	check "round $r: the point ran once" [ "$(grep -c 'new run in' "$d/p0000/log.txt")" -eq 1 ]
	check "round $r: the table is the reference's" [ "$(table "$d")" = "$(table twin_ref)" ]
done

# a point that another process holds (a SLURM task, another sweep) is put
# off while others are free: with point 0's lock held here, the sweep ends
# point 1 first, then waits for point 0
sweep twin.ini -o held --slurm
check "held: --slurm prepares the sweep ($status: $err)" [ "$status" -eq 0 ]
mkdir -p held/p0000
# the lock is held by a subshell; its sleeps of 0.1 s share the descriptor
# and end soon after it is killed
(
	exec 9>>held/p0000/point.lock
	flock 9
	for ((i = 0; i < 600; i++)); do sleep 0.1; done
) &
holder=$!
pids+=("$holder")
for ((i = 0; i < 1000; i++)); do
	flock -n held/p0000/point.lock true || break
	sleep 0.01
done
"$DCONE_BIN" sweep twin.ini -o held -q >"$tmp/out1" 2>"$tmp/err1" &
p1=$!
pids+=("$p1")
for ((i = 0; i < 1500; i++)); do
	[ ! -f held/p0001/point.json ] || break
	sleep 0.01
done
check "held: point 1 ended while point 0 was held" [ -f held/p0001/point.json ]
check "held: point 0 waited for its lock" [ ! -f held/p0000/point.json ]
kill "$holder"
s1=0
wait "$p1" || s1=$?
check "held: the sweep then ran point 0 (exit $s1: $(cat "$tmp/err1"))" [ "$(column held status 0)" = done ]

# ---- bad input: exit 2, one line, nothing written ------------------------------------
state() { find . -path ./out -prune -o -path ./err -prune -o -printf '%y %p %s %i %T@\n' | LC_ALL=C sort; }
bad() {
	local name=$1 args=$2 after lines
	shift 2
	# shellcheck disable=SC2086
	sweep $args
	after=$(state)
	check "$name: exit 2 (got $status)" [ "$status" -eq 2 ]
	mapfile -t lines <"$tmp/err"
	check "$name: one line on stderr: $err" [ "${#lines[@]}" -eq 1 ]
	for text in "$@"; do
		checks=$((checks + 1))
		case $err in *"$text"*) ;; *) fail "$name: error does not mention '$text': $err" ;; esac
	done
	checks=$((checks + 1))
	if [ "$baseline" != "$after" ]; then
		fail "$name: changed files: $(diff <(echo "$baseline") <(echo "$after") | head -5)"
		baseline=$after
	fi
}
printf '[base]\nR_p = 6\n[sweep]\nh = 0.05, abc\n' >bad_value.ini
printf '[sweep]\nh = log(0.05, 0.2)\n' >bad_log.ini
printf '[zip]\nR_r = 4, 5\nR_c = 1, 2, 3\n' >bad_zip.ini
printf '[base]\nR_p = 6\n[sweep]\nR_r = 4, 4.4, 7, 4.5\n' >changed.ini
mkdir -p notasweep && echo x >notasweep/file
baseline=$(state)
bad "bad value"      "bad_value.ini -o new"       "bad_value.ini line 4" "h = 'abc'" "not a number"
bad "bad log()"      "bad_log.ini -o new"         "bad_log.ini line 2" "h = 'log(0.05, 0.2)'" "3 arguments"
bad "bad zip"        "bad_zip.ini -o new"         "bad_zip.ini line 3" "R_c has 3 values" "R_r (line 2)"
bad "no plan file"   "absent.ini -o new"          "absent.ini" "No such file"
bad "plan changed"   "changed.ini -o ref"         "the plan changed" "point 0 has R_c = 11 in changed.ini (default), 2 in"
bad "not a sweep"    "plan.ini -o notasweep"      "notasweep is not empty"
bad "no -o"          "plan.ini"                   "-o DIR is required"
bad "bad -j"         "plan.ini -o new -j 0"       "-j" "'0'"
bad "--sbatch alone" "plan.ini -o new --sbatch time=1" "--sbatch goes with --slurm"
bad "collect: no sweep" "--collect notasweep"     "notasweep is not a sweep directory"
bad "point out of range" "--point 9 ref"          "point 9 is not in the sweep"
bad "point just past the end" "--point 4 ref"     "point 4 is not in the sweep in ref (points 0 to 3)"

# ---- the plans shipped in examples/ -------------------------------------------
# each is a valid plan (--list checks every point's parameters and writes
# nothing), so a typo in one is found here, not hours into a sweep
: "${DCONE_SOURCE_DIR:?DCONE_SOURCE_DIR must name the source tree}"
nplans=0
for f in "$DCONE_SOURCE_DIR"/examples/*.ini; do
	nplans=$((nplans + 1))
	sweep --list "$f"
	check "examples/${f##*/} is a valid plan (status $status: $err)" [ "$status" -eq 0 ]
done
check "examples/ has plans ($nplans)" [ "$nplans" -gt 0 ]

echo "$checks checks, $failures failures"
[ "$failures" -eq 0 ]
