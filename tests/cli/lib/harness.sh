# Shared harness of the shell tests that drive `dcone run` (sourced, not run).
# Sets up a scratch directory ($tmp, removed on exit, with background $pids
# killed), the check counters, and:
#   fail MESSAGE                  record a failure
#   check DESCRIPTION COMMAND...  the command must succeed
#   run ARGS...                   dcone run: stdout in $out, stderr in $err, status in $status
#   sweep ARGS...                 dcone sweep, the same way
#   physics FILE                  steps.csv without its last column (the wall time)
#   wait_for COND                 polls the shell condition COND for up to 60 s
# KEEP_TMP=1 keeps the scratch directory (for a look after a failure).
: "${DCONE_BIN:?DCONE_BIN must name the dcone program}"
case $DCONE_BIN in /*) ;; *) DCONE_BIN=$PWD/$DCONE_BIN ;; esac

tmp=$(mktemp -d)
pids=()
cleanup() {
	[ -n "${KEEP_TMP:-}" ] && { echo "kept $tmp" >&2; return; }
	for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
	rm -rf "$tmp"
}
trap cleanup EXIT
cd "$tmp"
failures=0
checks=0

fail() {
	echo "FAIL: $*" >&2
	failures=$((failures + 1))
}

check() {
	local what=$1
	shift
	checks=$((checks + 1))
	"$@" || fail "$what"
}

run() {
	status=0
	"$DCONE_BIN" run "$@" >"$tmp/out" 2>"$tmp/err" || status=$?
	out=$(<"$tmp/out")
	err=$(<"$tmp/err")
}

sweep() {
	status=0
	"$DCONE_BIN" sweep "$@" >"$tmp/out" 2>"$tmp/err" || status=$?
	out=$(<"$tmp/out")
	err=$(<"$tmp/err")
}

physics() { sed 's/,[^,]*$//' "$1"; }

wait_for() {
	local i
	for ((i = 0; i < 6000; i++)); do
		if eval "$1"; then return 0; fi
		sleep 0.01
	done
	return 1
}
