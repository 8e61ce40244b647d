# Sourced by scripts/bench.sh, scripts/validate.sh and
# bench/time_to_solution.sh: die (a message with the script's name, exit 1),
# bench_tmpdir, the source and build directories, and the dcone program
# (DCONE_BUILD_DIR and DCONE_BIN, which make sets, override).
die() { echo "$(basename "$0"): $*" >&2; exit 1; }

# A new temporary directory dcone-NAME.XXXXXX in $tmp, removed at exit, or
# kept (its path printed) with BENCH_KEEP=1.
bench_tmpdir() {
	tmp=$(mktemp -d "${TMPDIR:-/tmp}/dcone-$1.XXXXXX")
	if [ "${BENCH_KEEP:-0}" = 1 ]; then
		trap 'echo "$(basename "$0"): kept $tmp"' EXIT
	else
		trap 'rm -rf "$tmp"' EXIT
	fi
}

src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${DCONE_BUILD_DIR:-$src/build}
dcone=${DCONE_BIN:-$build/dcone}
[ -x "$dcone" ] || die "no dcone executable at $dcone (run make build, or set DCONE_BIN)"
