#!/usr/bin/env bash
# The figures of a run and of a fit are complete files in every format, the
# panels show the states just before and after the first cone (each with
# its snapshot, also when dump_every writes none there), and the script
# written beside each figure redraws it (where a python3 with matplotlib is
# found: /usr/bin/python3, Debian's python3-matplotlib, or python3).
set -euo pipefail

lib=$(cd "$(dirname "${BASH_SOURCE[0]}")/lib" && pwd)
# shellcheck source=lib/harness.sh
source "$lib/harness.sh"   # (it changes into the scratch directory)

figures=(force energy top_height top_S_pp profiles sheet3d)
png_ok() {   # the PNG signature first, the IEND chunk last
	[ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] &&
		[ "$(tail -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 49454e44ae426082 ]
}
pdf_ok() {   # "%PDF-" first, "%%EOF" on the last line
	[ "$(head -c 5 "$1")" = "%PDF-" ] && [ "$(tail -c 16 "$1" | tr -d '\r\n ' | tail -c 5)" = "%%EOF" ]
}
svg_ok() {   # well-formed XML whose root is an svg element
	python3 - "$1" <<'PY'
import sys, xml.etree.ElementTree as ET
sys.exit(0 if ET.parse(sys.argv[1]).getroot().tag.endswith("svg") else 1)
PY
}

# a small sheet whose first cone forms within ten steps; dump_every = 0:
# snapshots only at the first and last step but for the first cone's two
run -o r R_p=10 R_r=6.67 R_c=2 steps=10 eps_max=0.3 dump_every=0 -j 1 -q
check "the run succeeds (status $status: $err)" [ "$status" -eq 0 ]
k1=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["first_cone_step"])' r/summary.json)
check "a cone forms (first_cone_step = $k1)" [ "$k1" -gt 1 ]
check "step $((k1 - 1)), just before the first cone, has a snapshot" \
	[ -e "r/snapshots/$(printf 'step_%06d.dump' $((k1 - 1)))" ]
check "step $k1, the first cone's, has a snapshot" [ -e "r/snapshots/$(printf 'step_%06d.dump' "$k1")" ]
check "and its profile" [ -e "r/profiles/$(printf 'circ_step_%06d.csv' $((k1 - 1)))" ]
check "the panels show steps $((k1 - 1)), $k1 and 10" \
	grep -q "\"states\":\[{\"step\":$((k1 - 1)),[^]]*{\"step\":$k1,[^]]*{\"step\":10," r/figures/top_height.py
for f in "${figures[@]}"; do
	check "figures/$f.png is a complete PNG" png_ok "r/figures/$f.png"
	check "figures/$f.py is executable" [ -x "r/figures/$f.py" ]
done

# the force figure names what the force acts on and eps as the run defines
# it: the clamp and d/(R_r - R_c) here; the indenter and d/R_r (R_c = 0)
check "the clamp run's force figure: the clamp and d/(R_r - R_c)" \
	grep -q '"load_on":"clamp","eps_def":"d/(R_r - R_c)"' r/figures/force.py
run -o ri support=indent R_p=10 R_r=6.67 steps=2 eps_max=0.05 dump_every=0 -j 1 -q
check "an indented run succeeds (status $status: $err)" [ "$status" -eq 0 ]
check "its force figure: the indenter and d/R_r" \
	grep -q '"load_on":"indenter","eps_def":"d/R_r"' ri/figures/force.py
check "figures/force.png of the indented run is a complete PNG" png_ok ri/figures/force.png

# dcone plot --format
for fmt in pdf svg; do
	status=0
	"$DCONE_BIN" plot r --format $fmt >"$tmp/out" 2>"$tmp/err" || status=$?
	check "plot --format $fmt succeeds ($(cat "$tmp/err"))" [ "$status" -eq 0 ]
	for f in "${figures[@]}"; do
		[ "$f" = sheet3d ] && continue   # the 3-D view is drawn as an image
		check "figures/$f.$fmt is a complete ${fmt^^}" ${fmt}_ok "r/figures/$f.$fmt"
	done
	check "figures/sheet3d.png stays a complete PNG with --format $fmt" png_ok r/figures/sheet3d.png
done
status=0
"$DCONE_BIN" plot r --format gif >"$tmp/out" 2>"$tmp/err" || status=$?
check "plot --format gif is refused (status $status)" [ "$status" -eq 2 ]
check "naming the format: $(cat "$tmp/err")" grep -q "gif" "$tmp/err"
check "plot --per-panel succeeds" "$DCONE_BIN" plot r --per-panel
check "and the scripts say so" grep -q '"per_panel":true' r/figures/top_S_pp.py

# dcone fit on a sweep table of four points (F_c ~ gap^-2 within a decade)
mkdir fit
printf '%s\n' 'point,dir,R_p,R_r,R_c,h,E,status,F_c,n_w,theta_c' \
	'0,p0000,10,5.5,2,0.075,3600,done,0.57,6,0.50' \
	'1,p0001,10,6,2,0.075,3600,done,0.41,5,0.53' \
	'2,p0002,10,6.67,2,0.075,3600,done,0.33,5,0.55' \
	'3,p0003,10,7.5,2,0.075,3600,done,0.22,4,0.58' >fit/sweep.csv
status=0
"$DCONE_BIN" fit fit --relation fc_gap --relation fc_collapse >"$tmp/out" 2>"$tmp/err" || status=$?
check "dcone fit succeeds ($(cat "$tmp/err"))" [ "$status" -eq 0 ]
for f in fc_gap fc_collapse; do
	check "fits/$f.png is a complete PNG" png_ok "fit/fits/$f.png"
	check "fits/$f.py is executable" [ -x "fit/fits/$f.py" ]
done

# the redraw scripts, where matplotlib is
py=
for p in /usr/bin/python3 python3; do
	if "$p" -c 'import matplotlib' 2>/dev/null; then py=$p; break; fi
done
if [ -z "$py" ]; then
	echo "SKIP: no python3 with matplotlib (python3-matplotlib): the scripts are not run" >&2
else
	for s in r/figures/*.py fit/fits/*.py; do
		rm -f "${s%.py}.png"
		check "$s runs ($py)" "$py" "$s" >/dev/null 2>"$tmp/err"
		[ -s "$tmp/err" ] && cat "$tmp/err" >&2
		check "and redraws ${s%.py}.png whole" png_ok "${s%.py}.png"
	done
	check "a script writes the PDF it is asked for" "$py" r/figures/force.py pdf >/dev/null
	check "which is complete" pdf_ok r/figures/force.pdf
	check "no temporary file is left" [ -z "$(find r fit -name '*.tmp')" ]
fi

echo "$checks checks, $failures failures"
[ "$failures" -eq 0 ]
