#!/usr/bin/env bash
# The layers of the library point down (docs/architecture.md): no file of
# src/FOLDER includes a header of a folder above it, nor a public header
# (include/dcone/NAME.h) that belongs to a folder above it.  The order of
# the folders and the folder of each public header are read from
# docs/architecture.md itself (its "Layers, bottom to top:" line and its
# table of public headers), so the map and the code cannot drift apart:
# a folder or a public header the map does not name fails here too.
# Run by ctest; by hand: DCONE_SOURCE_DIR=. bash tests/cli/test_layers.sh
set -euo pipefail
src=${DCONE_SOURCE_DIR:?DCONE_SOURCE_DIR not set}
doc=$src/docs/architecture.md
[ -r "$doc" ] || { echo "FAIL: cannot read $doc" >&2; exit 1; }

order=$(sed -n 's/^Layers, bottom to top: *//p' "$doc" | tr -d '`.' | tr -s ' <' '\n\n' | sed '/^$/d')
[ -n "$order" ] || { echo "FAIL: no 'Layers, bottom to top:' line in $doc" >&2; exit 1; }
declare -A rank
i=0
for f in $order; do rank[$f]=$i; i=$((i + 1)); done
# | `dcone/NAME.h` | folder | ...
declare -A owner
while IFS='|' read -r _ h f _; do
	h=$(echo "$h" | tr -d ' `'); f=$(echo "$f" | tr -d ' `')
	owner[$h]=$f
done < <(grep -E '^\| `dcone/[a-z_0-9]+\.h` \|' "$doc")

fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }
for d in "$src"/src/*/; do
	d=$(basename "$d")
	[ -n "${rank[$d]+x}" ] || fail "src/$d is not in the layers of docs/architecture.md"
done
for h in "$src"/include/dcone/*.h; do
	h=dcone/$(basename "$h")
	[ -n "${owner[$h]+x}" ] || fail "$h is not in the public headers' table of docs/architecture.md"
done
checked=0
while IFS= read -r file; do
	from=$(echo "$file" | cut -d/ -f2)
	[ -n "${rank[$from]+x}" ] || continue
	while IFS= read -r inc; do
		case $inc in
		dcone/*) to=${owner[$inc]:-} ;;
		*/*) to=${inc%%/*} ;;
		*) continue ;;
		esac
		[ -n "$to" ] || { fail "$file includes $inc, which docs/architecture.md does not place"; continue; }
		[ -n "${rank[$to]+x}" ] || { fail "$file includes $inc of an unknown layer '$to'"; continue; }
		checked=$((checked + 1))
		if [ "${rank[$to]}" -gt "${rank[$from]}" ]; then
			fail "$file ($from) includes $inc ($to, a higher layer)"
		fi
	done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$src/$file")
done < <(cd "$src" && find src -name '*.[ch]' | sort)
# the public headers themselves: each at its folder's layer
for h in "${!owner[@]}"; do
	from=${owner[$h]}
	[ -r "$src/include/$h" ] || { fail "docs/architecture.md lists $h, which does not exist"; continue; }
	[ -n "${rank[$from]+x}" ] || { fail "$h: unknown layer '$from'"; continue; }
	while IFS= read -r inc; do
		to=${owner[$inc]:-}
		case $inc in dcone/*) ;; *) fail "public $h includes the internal $inc"; continue ;; esac
		[ -n "$to" ] || { fail "$h includes $inc, which docs/architecture.md does not place"; continue; }
		checked=$((checked + 1))
		[ "${rank[$to]}" -le "${rank[$from]}" ] || fail "$h ($from) includes $inc ($to, a higher layer)"
	done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$src/include/$h")
done
[ "$checked" -gt 50 ] || fail "only $checked includes checked: the scan found no source"
echo "$checked includes of src/ checked against the layers"
[ "$fails" -eq 0 ]
