#!/usr/bin/env bash
# dcone converge end to end on a tiny sheet (R_p = 6, R_r = 4, R_c = 1,
# h = 0.2; three levels q0 = 0.6, 0.45, 0.3375 mm, a constant ratio 4/3;
# 10 load steps to eps = 0.1, a few seconds a level): each level is an
# ordinary run directory of the sweep machinery with contact_radius = h/2;
# converge.csv and converge.json agree with each other and with the levels'
# summary.json and steps.csv (the force at eps = 0.05, a load step, and at
# 0.055, halfway between two); the extrapolated row is the constant-ratio
# Richardson formula applied to the values read back (computed here
# independently of the library's iteration); the observables a run without
# a cone does not define are flagged, not extrapolated.  A level that breaks
# the lattice's reach rule, q0 given as a parameter and levels out of order
# are refused before anything is written.  Other levels on the same
# directory are refused without --force and start afresh with it (a
# directory dcone converge did not write is never cleared); a finer level
# after the others is added without running them again; an
# interruption by SIGINT resumes to the same converge.csv.  converge.py
# redraws the figure.
# Run by ctest with DCONE_BIN set; by hand:
#   DCONE_BIN=build/dcone bash tests/cli/test_converge.sh
set -euo pipefail

# shellcheck source=lib/harness.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.sh"

conv() {
	status=0
	"$DCONE_BIN" converge "$@" >"$tmp/out" 2>"$tmp/err" || status=$?
	out=$(<"$tmp/out")
	err=$(<"$tmp/err")
}

cat >case.ini <<'INI'
R_p = 6
R_r = 4
R_c = 1
INI
base=(case.ini h=0.2 eps_max=0.1 steps=10 vtk=off dump_every=0)
levels=0.6,0.45,0.3375

conv -h
check "-h exits 0 and shows the usage" [ "$status" -eq 0 ]
check "-h names --q0" grep -q -- '--q0 LIST' "$tmp/out"

# ---- the run -----------------------------------------------------------------------
conv "${base[@]}" --q0 "$levels" --force-at 0.05,0.055 -o ref -q
check "converge exits 0 ($err)" [ "$status" -eq 0 ]
for k in 0 1 2; do
	check "level $k is an ordinary run directory" [ "$(wc -l <"ref/p000$k/steps.csv")" -eq 12 ]
	check "level $k: contact_radius = h/2" grep -q '"contact_radius":[[:space:]]*0.1,' "ref/p000$k/params.json"
done
check "the plan holds the levels" grep -q '^q0 = 0.6, 0.45, 0.3375$' ref/plan.ini
check "and the contact radius h/2" grep -q '^contact_radius = 0.1$' ref/plan.ini
for f in converge.csv converge.json converge.png converge.py sweep.csv; do
	check "ref/$f exists" [ -s "ref/$f" ]
done
check "converge.csv: a header and 6 observables x 4 rows" [ "$(wc -l <ref/converge.csv)" -eq 25 ]
check "the table on stdout has the extrapolation" grep -q '^force_at_0.05 ' "$tmp/out"

check "converge.csv and converge.json agree with the levels and the formula" python3 - ref <<'PY'
import csv, json, math, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/converge.csv")))
js = {o["name"]: o for o in json.load(open(d + "/converge.json"))["observables"]}
num = lambda v: float("nan") if v is None else float(v)
ok = True
def bad(msg):
    global ok
    ok = False
    print("FAIL:", msg, file=sys.stderr)
steps = []
for k in range(3):
    steps.append(list(csv.DictReader(open("%s/p%04d/steps.csv" % (d, k)))))
def force_at(k, e):
    r = steps[k]
    for a, b in zip(r, r[1:]):
        ea, eb = float(a["eps"]), float(b["eps"])
        if ea == e:
            return float(a["force"])
        if ea < e < eb:
            return float(a["force"]) + (float(b["force"]) - float(a["force"])) * (e - ea) / (eb - ea)
    return float("nan")
for name in ("F_c", "eps_c", "n_w", "theta_c_first", "force_at_0.05", "force_at_0.055"):
    lv = [r for r in rows if r["observable"] == name and r["level"] != "extrapolated"]
    ex = [r for r in rows if r["observable"] == name and r["level"] == "extrapolated"][0]
    vals = []
    for k in range(3):
        if name.startswith("force_at_"):
            want = force_at(k, float(name[9:]))
        else:
            want = num(json.load(open("%s/p%04d/summary.json" % (d, k)))[name])
        got = float(lv[k]["value"])
        if not (got == want or (math.isnan(got) and math.isnan(want))):
            bad("%s level %d: %r in converge.csv, %r in the level's files" % (name, k, got, want))
        if not (num(js[name]["levels"][k]["value"]) == got or math.isnan(got)):
            bad("%s level %d: converge.json differs" % (name, k))
        vals.append(want)
    f0 = float(ex["value"])
    if not (num(js[name]["f0"]) == f0 or math.isnan(f0)):
        bad("%s: f0 %r in converge.csv, %r in converge.json" % (name, f0, js[name]["f0"]))
    if any(math.isnan(v) for v in vals):   # no cone in so small a run: flagged, no f0
        if not (math.isnan(f0) and "missing-level" in js[name]["flags"]):
            bad("%s: undefined on a level but f0 = %r, flags %r" % (name, f0, js[name]["flags"]))
        continue
    # constant ratio r = 4/3: p = ln((f1 - f2)/(f2 - f3))/ln r, f0 = f3 + (f3 - f2)/(r^p - 1)
    r = 0.6 / 0.45
    p = math.log((vals[0] - vals[1]) / (vals[1] - vals[2])) / math.log(r)
    want0 = vals[2] + (vals[2] - vals[1]) / (r ** p - 1)
    gci = 1.25 * abs(vals[2] - vals[1]) / (r ** p - 1)
    for what, g, w in (("p", float(ex["p"]), p), ("f0", f0, want0), ("GCI", float(ex["gci"]), gci)):
        if not abs(g - w) <= 1e-9 * abs(w):
            bad("%s: %s = %r, the formula gives %r" % (name, what, g, w))
    if js[name]["flags"] and js[name]["flags"] != ["order-out-of-range"]:
        bad("%s: flags %r" % (name, js[name]["flags"]))
sys.exit(0 if ok else 1)
PY

# converge.py redraws converge.png, where matplotlib is
for py in /usr/bin/python3 python3 ""; do
	if [ -n "$py" ] && "$py" -c 'import matplotlib' 2>/dev/null; then break; fi
done
if [ -z "$py" ]; then
	echo "SKIP: no python3 with matplotlib (python3-matplotlib): converge.py is not run" >&2
else
	cp -r ref redraw
	rm redraw/converge.png
	check "converge.py runs ($py)" "$py" redraw/converge.py >/dev/null
	check "and redraws converge.png" [ -s redraw/converge.png ]
	rm -rf redraw
fi

# ---- refused before anything runs --------------------------------------------------
conv "${base[@]}" --q0 1.0,0.6,0.45 -o reach -q
check "a level that breaks the reach rule: exit 2 (got $status)" [ "$status" -eq 2 ]
check "the message names the level, the values and the way out: $err" \
	grep -q '^dcone converge: level 0 (q0 = 1 mm = 5 h): reach = ring_lip + contact_radius = 0.25 + 0.1 = 0.35 mm must exceed q0/sqrt(3) = 0.57735 mm, .*raise ring_lip above 0.47735 mm' "$tmp/err"
check "and nothing is written" [ ! -e reach ]
conv "${base[@]}" ring_lip=0.5 --q0 1.0,0.6,0.45 -o reach --observables F_c -q
check "with ring_lip = 0.5 the levels run ($err)" [ "$status" -eq 0 ]
rm -rf reach
conv "${base[@]}" q0=0.5 --q0 "$levels" -o q0set -q
check "q0 as a parameter: exit 2 ($err)" [ "$status" -eq 2 ] && check "says why" grep -q 'give the levels with --q0' "$tmp/err"
conv "${base[@]}" --q0 0.45,0.6 -o order -q
check "levels out of order: exit 2" [ "$status" -eq 2 ] && check "says so" grep -q 'coarse to fine' "$tmp/err"
check "nothing written for either" [ ! -e q0set ] && check "" [ ! -e order ]

# ---- nothing overwritten without --force -------------------------------------------
sum=$(md5sum ref/converge.csv ref/p0000/steps.csv)
conv "${base[@]}" --q0 0.6,0.45 --order 2 -o ref -q
check "other levels on ref: exit 2 (got $status)" [ "$status" -eq 2 ]
check "the message says the plan changed and names --force: $err" grep -q 'the plan changed.*--force' "$tmp/err"
check "ref untouched" [ "$(md5sum ref/converge.csv ref/p0000/steps.csv)" = "$sum" ]
mkdir other && echo keep >other/file
conv "${base[@]}" --q0 0.6,0.45 -o other --force -q
check "--force on a directory dcone converge did not write: exit 2" [ "$status" -eq 2 ]
check "and it is left as it was" [ "$(cat other/file)" = keep ]
cp -r ref forced
conv "${base[@]}" --q0 0.6,0.45 --order 2 --observables F_c --force-at 0.05 -o forced --force -q
check "--force starts afresh: exit 0 ($err)" [ "$status" -eq 0 ]
check "with the new levels" grep -q '^q0 = 0.6, 0.45$' forced/plan.ini
check "and no third level" [ ! -e forced/p0002 ]
check "two levels with an assumed order: flagged" grep -q '^force_at_0.05,extrapolated,.*"assumed-order"$' forced/converge.csv
rm -rf forced

# ---- a finer level added: the others kept -------------------------------------------
cp -r ref ext
sum=$(md5sum ext/p000[012]/steps.csv)
conv "${base[@]}" --q0 "$levels,0.253125" --force-at 0.05,0.055 -o ext
check "a finer level after the others: exit 0 ($err)" [ "$status" -eq 0 ]
check "it says so: $err" grep -q '^dcone converge: adding levels to ext (its levels are kept)$' "$tmp/err"
check "the three levels were not run again" [ "$(md5sum ext/p000[012]/steps.csv)" = "$sum" ]
check "the fourth is" [ "$(wc -l <ext/p0003/steps.csv)" -eq 12 ]
check "converge.csv: 6 observables x 5 rows" [ "$(wc -l <ext/converge.csv)" -eq 31 ]
check "four levels: the subsets' spread is reported" python3 -c '
import json, math, sys
o = {x["name"]: x for x in json.load(open("ext/converge.json"))["observables"]}["force_at_0.05"]
sys.exit(0 if o["subsets"] >= 2 and isinstance(o["spread"], float) and o["u"] == max(o["gci"], o["spread"]) else 1)'
rm -rf ext

# ---- SIGINT, then resume -----------------------------------------------------------
"$DCONE_BIN" converge "${base[@]}" --q0 "$levels" --force-at 0.05,0.055 -o b -q >"$tmp/out" 2>"$tmp/err" &
pid=$!
pids+=("$pid")
wait_for '[ -f b/p0000/point.json ] && [ -f b/p0001/checkpoint.bin ] && [ ! -f b/p0001/point.json ]' ||
	fail "the convergence never got midway"
kill -s INT "$pid"
status=0
wait "$pid" || status=$?
check "SIGINT: exit 130 (got $status: $(cat "$tmp/err"))" [ "$status" -eq 130 ]
check "SIGINT: says how to resume" grep -q 'interrupted; run the same command again to resume' "$tmp/err"
check "SIGINT: no report yet" [ ! -e b/converge.csv ]
conv "${base[@]}" --q0 "$levels" --force-at 0.05,0.055 -o b -q
check "resumed: exit 0 ($err)" [ "$status" -eq 0 ]
check "resumed: the same converge.csv" cmp -s ref/converge.csv b/converge.csv

echo "$checks checks, $failures failures"
[ "$failures" -eq 0 ]
