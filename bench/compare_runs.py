#!/usr/bin/env python3
"""Compare two quasi-static runs of the same case (steps.csv, events.csv)
within the bound the solver's tolerance allows, for a change of the solver's
path (not of the physics): both runs must report, step by step, equilibria
of the same branch, each certified to ftol.

    compare_runs.py OLD_RUN_DIR NEW_RUN_DIR [--tmax T] [--lmin L]

The bounds (docs/performance.md, "Comparing two solver paths"):

- force on the support F: two equilibria x, x' of one branch at one load,
  with free-particle residuals r, r' (each particle's force below ftol),
  differ by dx = H^-1 (r' - r) on the free dofs; F changes by
  dF = (dF/dx) dx = t . (r' - r), t = dx/dd the branch's tangent (the
  clamp's row of H times H^-1).  So |dF| <= 2 ftol sum_i |t_i|
  <= 2 ftol n_free t_max, t_max the largest particle speed dx/dd along the
  branch (default 3: smooth steps of the default experiment move no
  particle by more than 2.7 dd).
- energies: E(x') - E(x) is second order in dx away from the residual:
  |dE| <= 2 (2 ftol)^2 n_dof / lambda_min, lambda_min the smallest
  eigenvalue of H on the branch (default 8e-6 N/mm, measured at eps 0.1 by
  bench_factor; the soft wrinkle modes).
- the largest penetration: the contact force of a particle changes by no
  more than the force bound, its penetration by that over contact_k;
- residual: below ftol in both (on converged steps).
- counts that must not change: converged, stable, n_contact (a contact
  whose penetration is below ftol/k may come and go: reported, not failed),
  n_w, n_cones, n_narrow; events: the same steps, cone counts and new
  cones' centres and half-angles (to 1e-6), the forces within the force
  bound.
The columns of the solver's path (iterations, n_shifted, seconds, time)
are not compared.  Exit status 0 when every check holds.
"""
import argparse
import csv
import math
import os
import re
import sys

PATH_COLS = {"iterations", "n_shifted", "seconds", "time", "step"}
EXACT_COLS = {"converged", "stable", "n_w", "n_cones", "n_narrow"}
SOFT_COLS = {"n_contact"}
ENERGY_COLS = {"E_stretch", "E_bend", "E_contact", "E_kin"}
FORCE_COLS = {"force"}
ANGLE_TOL = 1e-6


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    try:
        return float(s)
    except ValueError:
        return math.nan


def same(a, b, tol):
    if math.isnan(a) and math.isnan(b):
        return True, 0.0
    d = abs(a - b)
    return d <= tol, d


def params(run):
    """ftol and the number of free particles, from the run's log."""
    ftol, nfree, k = 1e-8, None, 3000.0
    try:
        with open(os.path.join(run, "log.txt")) as f:
            for line in f:
                m = re.search(r"\bftol = ([0-9.eE+-]+)", line)
                if m:
                    ftol = float(m.group(1))
                m = re.search(r"\bcontact_k = ([0-9.eE+-]+)", line)
                if m:
                    k = float(m.group(1))
                m = re.search(r"(\d+) free particles", line)
                if m and nfree is None:
                    nfree = int(m.group(1))
    except OSError:
        pass
    return ftol, nfree, k


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--tmax", type=float, default=3.0,
                    help="largest particle speed dx/dd along the branch (default 3)")
    ap.add_argument("--lmin", type=float, default=8e-6,
                    help="smallest eigenvalue of H on the branch [N/mm] (default 8e-6)")
    ap.add_argument("--nfree", type=int, default=0,
                    help="free particles (default: from log.txt, else 5046)")
    a = ap.parse_args()
    ftol, nfree, k = params(a.old)
    nfree = a.nfree or nfree or 5046
    fbound = 2.0 * ftol * nfree * a.tmax
    ebound = 2.0 * (2.0 * ftol) ** 2 * 3 * nfree / a.lmin
    pbound = fbound / k
    print(f"ftol {ftol:g} N, {nfree} free particles: force bound {fbound:.3g} N "
          f"(t_max {a.tmax:g}), energy bound {ebound:.3g} mJ (lambda_min {a.lmin:g} N/mm), "
          f"penetration bound {pbound:.3g} mm (contact_k {k:g})")
    ok = True
    so, sn = read_csv(os.path.join(a.old, "steps.csv")), read_csv(os.path.join(a.new, "steps.csv"))
    if len(so) != len(sn) or (so and list(so[0]) != list(sn[0])):
        print(f"steps.csv: {len(so)} against {len(sn)} rows, or other columns: FAIL")
        return 1
    worst = {}
    soft = []
    for ro, rn in zip(so, sn):
        for c in ro:
            if c in PATH_COLS:
                continue
            x, y = num(ro[c]), num(rn[c])
            if c in EXACT_COLS:
                good, d = x == y or (math.isnan(x) and math.isnan(y)), abs(x - y)
            elif c in SOFT_COLS:
                good, d = True, abs(x - y)
                if x != y:
                    soft.append((ro["step"], c, ro[c], rn[c]))
            elif c in FORCE_COLS:
                good, d = same(x, y, fbound)
            elif c in ENERGY_COLS:
                good, d = same(x, y, ebound)
            elif c == "residual":
                good, d = (x < ftol and y < ftol) or (ro["converged"] == "0"), abs(x - y)
            elif c == "max_penetration":
                good, d = same(x, y, pbound)
            elif c in ("theta_c", "A_w"):
                good, d = same(x, y, ANGLE_TOL * max(1.0, abs(x)))
            else:
                good, d = same(x, y, 1e-9 * max(1.0, abs(x)))
            w = worst.get(c, (0.0, None, True))
            if not math.isnan(d) and d >= w[0]:
                worst[c] = (d, ro["step"], w[2] and good)
            elif not good:
                worst[c] = (w[0], w[1], False)
            if not good:
                ok = False
                print(f"steps.csv step {ro['step']} {c}: {ro[c]} against {rn[c]}: FAIL")
    for c, (d, k, good) in worst.items():
        print(f"steps.csv {c:16s} largest difference {d:.3g} (step {k}) {'ok' if good else 'FAIL'}")
    for k, c, x, y in soft:
        print(f"steps.csv step {k} {c}: {x} against {y} (a contact at the lip's edge)")
    eo, en = read_csv(os.path.join(a.old, "events.csv")), read_csv(os.path.join(a.new, "events.csv"))
    if len(eo) != len(en):
        print(f"events.csv: {len(eo)} against {len(en)} events: FAIL")
        ok = False
    for ro, rn in zip(eo, en):
        for c in ro:
            x, y = num(ro[c]), num(rn[c])
            if c.startswith("force"):
                good, d = same(x, y, fbound)
            elif c in ("centre", "theta_c"):
                good, d = same(x, y, ANGLE_TOL)
            else:
                good, d = x == y or (math.isnan(x) and math.isnan(y)), abs(x - y)
            if not good:
                ok = False
                print(f"events.csv step {ro['step']} {c}: {ro[c]} against {rn[c]}: FAIL")
    print(f"events.csv: {len(eo)} against {len(en)} events, "
          f"{'equal within the bounds' if ok else 'DIFFERENT'}")
    print("result:", "equal within the bounds" if ok else "DIFFERENT")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
