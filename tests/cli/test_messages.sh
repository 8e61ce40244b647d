#!/usr/bin/env bash
# Messages blame the right key, and a run's case.ini serves as a case file:
# bend_factor = 0 runs quasi-static (the damped protocol's keys are neither
# derived nor checked for it); a value, word or option holding a newline or
# another control byte, and a binary file read as a dump, give a one-line
# message with those bytes escaped; 'dcone analyze DIR cone_touch=nan' is a
# usage error (exit 2); 'dcone run -c RUN/case.ini' with another eps_max or h
# derives the auto values anew (case.ini records them as auto), for the
# quasi-static and the damped protocol; a run directory whose case.ini holds
# the resolved values (as dcone wrote it before) still resumes;
# export-lammps refuses self_contact = on and the particle ring with Hertz's
# law with exit 2 and writes nothing.
# Run by ctest with DCONE_BIN set; by hand:
#   DCONE_BIN=build/dcone bash tests/cli/test_messages.sh
set -euo pipefail

# shellcheck source=lib/harness.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.sh"

tiny=(R_p=6 R_r=4 R_c=2 h=0.05 steps=3 eps_max=0.05 -j 1 -q)

# value KEY FILE: KEY's value in params.json FILE
value() { sed -n "s/^[[:space:]]*\"$1\":[[:space:]]*\\([^,]*\\),\\{0,1\\}\$/\\1/p" "$2"; }

# ---- bend_factor = 0 is a quasi-static run's to make ---------------------------
# (a membrane: no bending stiffness, so a compressed sheet has no unique
# equilibrium and the steps may not converge; max_iter keeps them short)
run "${tiny[@]}" steps=1 eps_max=0.01 bend_factor=0 max_iter=20 -o membrane
check "bend_factor = 0 is accepted (exit $status; 2 is a refusal: $err)" [ "$status" -ne 2 ]
check "bend_factor = 0: no damped-only key is blamed: $err" eval '! grep -q "md_" "$tmp/err"'
check "bend_factor = 0: the run has its 2 steps" [ "$(wc -l <membrane/steps.csv 2>/dev/null || echo 0)" -eq 3 ]

# ---- control characters are escaped ---------------------------------------------
run "${tiny[@]}" $'h=0.05\nX' -o nl
check "a value with a newline: exit 2 (got $status)" [ "$status" -eq 2 ]
check "a value with a newline: one line on stderr ($(wc -l <"$tmp/err"))" [ "$(wc -l <"$tmp/err")" -eq 1 ]
check "a value with a newline: it is escaped: $err" grep -qF "h = '0.05\\nX' is not a number (from the command line)" "$tmp/err"
run "${tiny[@]}" $'steps\x1b[2J' -o esc
check "a bare word with an escape byte: exit 2 (got $status)" [ "$status" -eq 2 ]
check "a bare word with an escape byte: shown as \\x1b: $err" grep -qF "'steps\\x1b[2J'" "$tmp/err"

run $'--fo\nbar' -o x
check "an unknown option with a newline: exit 2 (got $status)" [ "$status" -eq 2 ]
check "an unknown option with a newline: one line, escaped: $err" grep -qxF "dcone run: unknown option '--fo\\nbar'. See 'dcone run -h'." "$tmp/err"

# a binary file given as a dump: its bytes are shown as escapes
printf '\177ELF\002\001\001\n' >elf.dump
status=0
"$DCONE_BIN" analyze --dump elf.dump R_p=6 R_r=4 R_c=2 h=0.05 -o elf >"$tmp/out" 2>"$tmp/err" || status=$?
check "analyze --dump of a binary file fails (got $status)" [ "$status" -ne 0 ]
check "... with its bytes escaped: $(cat -v "$tmp/err")" grep -qF "found '\x7fELF\x02\x01\x01'" "$tmp/err"
check "... on one line" [ "$(wc -l <"$tmp/err")" -eq 1 ]

# ---- a run, then its case.ini as a case file -------------------------------------
run "${tiny[@]}" -o a
check "tiny run exits 0 ($err)" [ "$status" -eq 0 ]
check "case.ini records q0 as auto, its value in the comment" grep -q '^q0  *= auto  *; mm, auto = 0.5: 10 h$' a/case.ini
check "case.ini records the damped-only hold_at_eps as auto" grep -q '^hold_at_eps  *= auto ' a/case.ini
check "params.json has the resolved q0" [ "$(value q0 a/params.json)" = 0.5 ]
check "params.json: no md_mass for a quasi-static run" [ "$(value md_mass a/params.json)" = null ]

# analyze's own parameters: a bad value is a usage error
status=0
"$DCONE_BIN" analyze a cone_touch=nan -o an >"$tmp/out" 2>"$tmp/err" || status=$?
check "analyze DIR cone_touch=nan exits 2 (got $status: $(cat "$tmp/err"))" [ "$status" -eq 2 ]
check "analyze DIR cone_touch=nan names it" grep -q 'cone_touch = nan.*command line' "$tmp/err"

run -c a/case.ini eps_max=0.04 -q -o b
check "-c a/case.ini eps_max=0.04 exits 0 ($err)" [ "$status" -eq 0 ]
check "... and runs to eps_max = 0.04" [ "$(tail -1 b/steps.csv | cut -d, -f2)" = 0.040000000000000001 ]
run -c a/case.ini h=0.04 -q -o c
check "-c a/case.ini h=0.04 exits 0 ($err)" [ "$status" -eq 0 ]
check "... and derives q0 = 10 h anew" [ "$(value q0 c/params.json)" = 0.4 ]
check "... and cone_touch = h/4" [ "$(value cone_touch c/params.json)" = 0.01 ]

# the damped protocol: hold_at_eps (auto: eps_max) follows another eps_max
damped=(R_p=6 R_r=4 R_c=2 h=0.05 protocol=damped pull_speed=0.5 steps=1 eps_max=0.01 -j 1 -q)
run "${damped[@]}" -o d
check "damped run exits 0 ($err)" [ "$status" -eq 0 ]
check "damped: case.ini records md_dt as auto" grep -q '^md_dt  *= auto  *; ms, auto = [0-9.e-]*: ' d/case.ini
run -c d/case.ini eps_max=0.005 -q -o d2
check "-c d/case.ini eps_max=0.005 exits 0 ($err)" [ "$status" -eq 0 ]
check "... with hold_at_eps = eps_max = 0.005" [ "$(value hold_at_eps d2/params.json)" = 0.005 ]
check "... and md_dt as in d" [ "$(value md_dt d2/params.json)" = "$(value md_dt d/params.json)" ]

# ---- resume: the fingerprint is of the resolved values -------------------------
# a case.ini with the auto values written out, as dcone wrote it before,
# resumes the same run (here complete: resume checks the checkpoint's
# fingerprint, then has nothing to do)
cp a/case.ini "$tmp/auto.ini"
sed -E 's/^([A-Za-z_0-9]+) +=  *auto +; ([^,]*), auto = ([^:]*):.*/\1 = \3 ; \2/' "$tmp/auto.ini" >a/case.ini
check "the written-out case.ini has no derived auto left" eval '! grep -q "auto = " a/case.ini'
run --resume -o a
check "resume with the written-out case.ini: exit 0 ($err)" [ "$status" -eq 0 ]
check "... finds the run complete: $out" grep -q 'is complete: nothing to resume' "$tmp/out"
cp "$tmp/auto.ini" a/case.ini
run --resume -o a
check "resume with the case.ini of auto values: exit 0 ($err)" [ "$status" -eq 0 ]
check "... finds the run complete: $out" grep -q 'is complete: nothing to resume' "$tmp/out"

# ---- export-lammps refuses what no deck holds, before writing anything ------
# (self-contact; the particle ring with a contact law nm/cut cannot hold)
for bad in "self_contact=on|self_contact" "ring_model=particles contact_law=hertz|contact_law = hertz"; do
	keys=${bad%%|*} blamed=${bad#*|}
	status=0
	# shellcheck disable=SC2086
	"$DCONE_BIN" export-lammps "${tiny[@]:0:4}" $keys -o deck_refused >"$tmp/out" 2>"$tmp/err" || status=$?
	err=$(<"$tmp/err")
	check "export-lammps $keys: exit 2 (got $status)" [ "$status" -eq 2 ]
	check "export-lammps $keys: the message names $blamed: $err" grep -qF "$blamed" "$tmp/err"
	check "export-lammps $keys: nothing written" [ ! -e deck_refused ]
done

if [ "$failures" -ne 0 ]; then
	echo "test_messages: $failures of $checks checks failed" >&2
	exit 1
fi
echo "test_messages: all $checks checks passed"
