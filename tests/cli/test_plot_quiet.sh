#!/usr/bin/env bash
# Drawing figures writes nothing on stderr: `dcone run` and `dcone plot`
# stay silent also where PLplot and the font libraries under it talk on
# their own (PLplot prints PLPLOT_LIB="..." on stderr for each of its data
# files it does not find where PLPLOT_LIB points, then takes the installed
# ones; fontconfig says it cannot load a FONTCONFIG_FILE that does not
# exist), and the figures are the same bytes as in a plain environment.
set -euo pipefail

lib=$(cd "$(dirname "${BASH_SOURCE[0]}")/lib" && pwd)
# shellcheck source=lib/harness.sh
source "$lib/harness.sh"   # (it changes into the scratch directory)

mkdir empty
odd=(env PLPLOT_LIB="$tmp/empty" PLPLOT_HOME="$tmp/empty" FONTCONFIG_FILE="$tmp/empty/fonts.conf")

run -o r R_p=10 R_r=6.67 R_c=2 steps=4 eps_max=0.1 dump_every=0 -j 1 -q
check "the run succeeds (status $status: $err)" [ "$status" -eq 0 ]
check "and writes nothing on stderr: $err" [ -z "$err" ]

status=0
"$DCONE_BIN" plot r >"$tmp/out" 2>"$tmp/err" || status=$?
check "dcone plot succeeds (status $status)" [ "$status" -eq 0 ]
check "and writes nothing on stderr: $(head -c 300 "$tmp/err")" [ ! -s "$tmp/err" ]
mkdir plain
cp r/figures/*.png plain/

status=0
"${odd[@]}" "$DCONE_BIN" plot r >"$tmp/out" 2>"$tmp/err" || status=$?
check "dcone plot with PLPLOT_LIB at an empty directory succeeds (status $status)" \
	[ "$status" -eq 0 ]
check "and writes nothing on stderr: $(head -c 300 "$tmp/err")" [ ! -s "$tmp/err" ]
for f in plain/*.png; do
	check "figures/${f#plain/} is the same bytes as in a plain environment" \
		cmp -s "$f" "r/figures/${f#plain/}"
done

status=0
"${odd[@]}" "$DCONE_BIN" run -o r2 R_p=10 R_r=6.67 R_c=2 steps=4 eps_max=0.1 dump_every=0 \
	-j 1 -q >"$tmp/out" 2>"$tmp/err" || status=$?
check "dcone run there succeeds (status $status)" [ "$status" -eq 0 ]
check "and writes nothing on stderr: $(head -c 300 "$tmp/err")" [ ! -s "$tmp/err" ]

echo "$checks checks, $failures failures"
[ "$failures" -eq 0 ]
