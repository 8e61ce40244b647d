#!/usr/bin/env bash
# A SIGTERM is never lost, whenever it comes: dcone run on the default sheet
# is sent SIGTERM at 0, 15, ..., 300 ms after its start, and every run ends
# with exit status 143, interrupted (or killed before it began), never run
# to its end with 0.  The window that matters is the Hessian's ordering:
# METIS, called by CHOLMOD, traps SIGTERM while it runs, so a handler-based
# stop lost a signal that came then (measured on this 2-core machine: the
# ordering of the default sheet runs about 40-60 ms after the start, and
# the program of 30088ae exited 0 after the whole run at one to three of
# the delays 45-75 ms, 143 at every other; this test failed on it in each
# of three runs, 6, 2 and 4 checks).  The sweep of delays is wide so that
# the window is crossed on a slower or busier machine too; the test cannot
# fail when no signal is lost.
# ctest-labels: slow
# Run by ctest with DCONE_BIN set; by hand:
#   DCONE_BIN=build/dcone bash tests/cli/test_run_signals.sh
set -euo pipefail

# shellcheck source=lib/harness.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.sh"

for ((ms = 0; ms <= 300; ms += 15)); do
	rm -rf r
	"$DCONE_BIN" run steps=2 eps_max=0.01 -j 1 -q -o r >"$tmp/out" 2>"$tmp/err" &
	pid=$!
	pids+=("$pid")
	sleep "$(printf '0.%03d' "$ms")"
	kill -s TERM "$pid" 2>/dev/null || fail "SIGTERM at $ms ms: the run had already ended"
	status=0
	wait "$pid" || status=$?
	check "SIGTERM at $ms ms: exit 143 (got $status: $(tr '\n' ' ' <"$tmp/err"))" [ "$status" -eq 143 ]
	if [ -f r/log.txt ]; then
		check "SIGTERM at $ms ms: the run did not go on to its end" \
			bash -c '! grep -q "done: exit status 0" r/log.txt'
	fi
done
if [ "$failures" -ne 0 ]; then
	echo "test_run_signals: $failures of $checks checks failed" >&2
	exit 1
fi
echo "test_run_signals: all $checks checks passed"
