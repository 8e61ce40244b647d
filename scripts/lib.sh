# Sourced by scripts/bench.sh and scripts/validate.sh: die (a message with
# the script's name, exit 1), the source and build directories, and the
# dcone program (DCONE_BUILD_DIR and DCONE_BIN, which make sets, override).
die() { echo "$(basename "$0"): $*" >&2; exit 1; }

src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${DCONE_BUILD_DIR:-$src/build}
dcone=${DCONE_BIN:-$build/dcone}
[ -x "$dcone" ] || die "no dcone executable at $dcone (run make build, or set DCONE_BIN)"
