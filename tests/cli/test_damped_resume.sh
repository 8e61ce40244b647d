#!/usr/bin/env bash
# dcone run with protocol = damped on a tiny sheet: a run interrupted
# (SIGINT) after a row and resumed gives the same steps.csv (bit for bit,
# but the wall time) and snapshots as an uninterrupted run, including the
# row at the end of a hold; the rows have E_kin and time; the summary and
# the log report the force change during the hold.
# Run by ctest with DCONE_BIN and DCONE_SOURCE_DIR set; by hand:
#   DCONE_BIN=build/dcone bash tests/cli/test_damped_resume.sh
set -euo pipefail

# shellcheck source=lib/harness.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.sh"

# 5 grid rows (eps 0..0.08) and the hold row after the last
args=(R_p=6 R_r=4 R_c=2 h=0.05 protocol=damped pull_speed=0.12 steps=4 eps_max=0.08 hold_time=0.05
      dump_every=2 -j 1 -q)
run "${args[@]}" -o ref
check "reference damped run exits 0 ($err)" [ "$status" -eq 0 ]
check "steps.csv has 6 rows and a header" [ "$(wc -l <ref/steps.csv)" -eq 7 ]
check "steps.csv has E_kin and time" grep -q '^step,.*,E_kin,time,' ref/steps.csv
check "the summary reports the hold" grep -q '^hold  *F .* N during .* ms at eps = 0.08' "$tmp/out"
check "the log reports the hold" grep -q 'hold at eps 0.08 for .* ms: F .* -> .* N' ref/log.txt
# the hold row: same eps and d as the row before, later time
awk -F, 'NR == 6 { e = $2; d = $3; t = $0 } NR == 7 { exit !($2 == e && $3 == d) }' ref/steps.csv ||
	fail "the hold row repeats eps and d of the row where the clamp stopped"

old=""
"$DCONE_BIN" run "${args[@]}" -o b >"$tmp/out" 2>"$tmp/err" &
pid=$!
pids+=("$pid")
for ((i = 0; i < 3000; i++)); do
	# interrupt once a row after step 0 is committed
	if [ -f b/checkpoint.bin ] && [ "$(wc -l <b/steps.csv 2>/dev/null || echo 0)" -ge 3 ]; then
		break
	fi
	sleep 0.01
done
kill -s INT "$pid" 2>/dev/null || true
status=0
wait "$pid" || status=$?
err=$(<"$tmp/err")
check "SIGINT: exit 130 (got $status: $err)" [ "$status" -eq 130 ]
check "SIGINT: stopped before the end" [ "$(wc -l <b/steps.csv)" -lt 7 ]
run --resume -q -o b
check "resume exits 0 ($err)" [ "$status" -eq 0 ]
check "resumed damped run = uninterrupted run (steps.csv)" \
	[ "$(physics ref/steps.csv)" = "$(physics b/steps.csv)" ]
for f in ref/snapshots/*.dump; do
	check "resumed damped run = uninterrupted run ($(basename "$f"))" \
		cmp -s "$f" "b/snapshots/$(basename "$f")"
done

echo "$checks checks, $failures failures"
[ "$failures" -eq 0 ]
