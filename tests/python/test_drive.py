"""Driving libdcone from Python: dcone.Experiment and dcone.run."""
import csv
import json
import os
import re
import subprocess

import numpy as np
import pytest

import dcone
from conftest import SMALL, cli


def steps_rows(path):
    with open(path, newline="") as f:
        r = list(csv.reader(f))
    return r[0], [[float(v) for v in row] for row in r[1:]]


def test_experiment_steps_equal_the_programs_run(small_run):
    """Every column of every row as the program's steps.csv has it (the
    same library calls on the same parameters), but the wall time."""
    header, want = steps_rows(small_run / "steps.csv")
    with dcone.Experiment(SMALL) as ex:
        assert ex.columns == header
        assert ex.units == dcone.units.STEPS  # the reader's table = the library's
        got = [[row[c] for c in header] for row in ex]
        assert ex.done and ex.step_index == ex.last_step == 4
        with pytest.raises(dcone.DconeError, match="every step is done"):
            ex.step()
    keep = [j for j, c in enumerate(header) if c != "seconds"]
    for g, w in zip(got, want):
        assert np.array_equal(np.array(g)[keep], np.array(w)[keep], equal_nan=True)


def test_positions_forces_energies_after_each_step(small_run):
    r = dcone.read_run(small_run)
    with dcone.Experiment(SMALL) as ex:
        free = ~ex.clamped
        for row in ex:
            f = ex.forces()
            e = ex.energies
            # the energies of the record, to round-off (the same sums)
            for key, col in (("stretch", "E_stretch"), ("bend", "E_bend"),
                             ("contact", "E_contact")):
                assert e[key] == pytest.approx(row[col], rel=1e-12, abs=1e-300)
            assert e["total"] == pytest.approx(e["stretch"] + e["bend"] + e["contact"],
                                               rel=1e-12)
            # equilibrium: the residual is the largest free force, within ftol
            fmax = np.linalg.norm(f[free], axis=1).max()
            assert fmax == pytest.approx(row["residual"], rel=1e-9, abs=1e-15)
            assert row["residual"] <= float(r.params["ftol"])
            # the reaction on the clamp is the force column: -sum of f_z
            # over the clamped particles (dE/dd, the clamp moves along z)
            assert -f[~free, 2].sum() == pytest.approx(row["force"], rel=1e-9, abs=1e-12)
            if int(row["step"]) in r.snapshots:
                assert np.array_equal(ex.positions, r.snapshots[int(row["step"])].x)
            cones = [c for c in ex.cones if c["major"]]
            assert len(cones) == row["n_cones"]
            if cones:
                mean = np.mean([c["half_angle"] for c in cones])
                assert mean == pytest.approx(row["theta_c"], rel=1e-15)


def test_lattice(small_run):
    lat = dcone.read_run(small_run).lattice()
    q0 = 0.5
    x0 = lat["reference"]
    n = len(x0)
    assert n == 517 and lat["clamped"].sum() == dcone.read_run(small_run).params["n_clamped"]
    b = lat["bonds"]
    assert np.allclose(np.linalg.norm(x0[b[:, 0]] - x0[b[:, 1]], axis=1), q0, rtol=1e-12)
    t = lat["triangles"]
    a, bb, c = x0[t[:, 0]], x0[t[:, 1]], x0[t[:, 2]]
    cross = np.cross(bb - a, c - a)[:, 2] / 2
    # equilateral, side q0, counter-clockwise seen from +z
    assert np.allclose(cross, np.sqrt(3) / 4 * q0 ** 2, rtol=1e-12)
    edges = {tuple(sorted(e)) for e in b.tolist()}
    for tri in t.tolist():
        for k in range(3):
            assert tuple(sorted((tri[k], tri[(k + 1) % 3]))) in edges
    # the disk of radius R_p: its area within one strip of q0 at the edge
    area = len(t) * np.sqrt(3) / 4 * q0 ** 2
    assert np.pi * (6 - q0) ** 2 < area < np.pi * 6 ** 2
    tr = lat["triplets"]
    mid = x0[tr[:, 1]]
    assert np.allclose((x0[tr[:, 0]] + x0[tr[:, 2]]) / 2, mid, atol=1e-12)


def test_errors_are_exceptions_with_the_librarys_message():
    with pytest.raises(dcone.DconeError, match=r"h = -1 must be > 0 \(from Python\)") as e:
        dcone.Experiment({"h": -1})
    assert e.value.status == "DC_EINVAL"
    with pytest.raises(dcone.DconeError, match="unknown parameter 'Rp'.*did you mean 'R_p'"):
        dcone.Case({"Rp": 6})


def normalized_log(path):
    """log.txt without what differs between two runs of one build: the
    time stamp of every line and every wall time ("0.123 s")."""
    out = []
    for line in open(path, encoding="utf-8"):
        line = re.sub(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ ", "", line)
        out.append(re.sub(r"\b\d+\.\d+ s\b", "T s", line))
    return out


def tree(d):
    return sorted(os.path.relpath(os.path.join(r, f), d)
                  for r, _, fs in os.walk(d) for f in fs)


def test_run_equals_the_programs_run_directory(small_run, tmp_path):
    """dcone.run writes the directory dcone run writes: every file byte for
    byte, except what holds a wall time: steps.csv's last column
    (seconds), summary.json's wall_seconds, log.txt's time stamps and
    timings, and checkpoint.bin (it stores steps.csv with its seconds)."""
    first = open(small_run / "log.txt").readline()
    command = first.split(": ", 1)[1].rstrip("\n")   # what the program logged
    out = tmp_path / "py"
    # the same sources as the program's, so that the comments agree too
    status = dcone.run(SMALL, out=str(out),
                       command=command.replace(str(small_run), str(out)),
                       source="the command line")
    assert status == 0
    assert tree(out) == tree(small_run)
    exact = [f for f in tree(out) if f not in ("steps.csv", "summary.json", "log.txt",
                                                 "checkpoint.bin", "run.lock")]
    assert "figures/force.png" in exact and "snapshots/step_000004.dump" in exact
    for f in exact:
        assert (out / f).read_bytes() == (small_run / f).read_bytes(), f
    cut = [re.sub(r",[^,]*$", "", line) for line in open(out / "steps.csv")]
    assert cut == [re.sub(r",[^,]*$", "", line) for line in open(small_run / "steps.csv")]
    a, b = json.load(open(out / "summary.json")), json.load(open(small_run / "summary.json"))
    a.pop("wall_seconds"), b.pop("wall_seconds")
    assert a == b
    la = normalized_log(out / "log.txt")
    lb = [line.replace(str(small_run), str(out)) for line in normalized_log(small_run / "log.txt")]
    assert la == lb and la[-1] == "done: exit status 0\n"
    assert (out / "checkpoint.bin").stat().st_size > 0


def test_run_refuses_and_resumes(small_run, tmp_path):
    out = tmp_path / "r"
    assert dcone.run(SMALL, out=out) == 0
    with pytest.raises(dcone.DconeError, match="not empty") as e:
        dcone.run(SMALL, out=out)
    assert e.value.status == "DC_EEXIST"
    # a complete run resumes to nothing; the program reads what Python wrote
    assert dcone.run(out=out, resume=True) == 0
    p = subprocess.run([os.environ["DCONE_BIN"], "run", "--resume", "-o", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0 and "is complete" in p.stdout
    with pytest.raises(dcone.DconeError, match="keeps its parameters"):
        dcone.run({"h": 0.06}, out=out, resume=True)
    assert "from Python" in (out / "case.ini").read_text()


def test_exports_only_the_public_api():
    """libdcone.so's dynamic symbols are names the public headers declare."""
    src = os.environ["DCONE_SOURCE_DIR"]
    hdr = os.path.join(src, "include", "dcone")
    names = set()
    for h in os.listdir(hdr):
        names |= set(re.findall(r"dc_[A-Za-z0-9_]+", open(os.path.join(hdr, h)).read()))
    nm = subprocess.run(["nm", "-D", "--defined-only", os.environ["DCONE_LIB"]],
                        capture_output=True, text=True, check=True).stdout
    syms = {line.split()[-1].split("@")[0] for line in nm.splitlines()
            if line.split()[-2:-1] != ["A"]}
    assert syms and syms <= names, sorted(syms - names)
    assert {"dc_case_run", "dc_driver_step", "dc_rundir_open", "dc_version"} <= syms
    # internal functions (src/linalg/split.h, src/io/json.h) stay hidden
    assert not syms & {"dc_split_create", "dc_json_write", "dc_ini_parse"}


def test_step_to_unloads_quasistatically(small_run):
    """Experiment.step_to: a height one load step away is that load step
    (every value equal); unloaded to d = 0 the sheet is flat again: no
    particle on the ring, so the clamp's force is minus the sum of the free
    particles' forces, each below ftol, at most n_free * ftol."""
    with dcone.Experiment(SMALL) as a, dcone.Experiment(SMALL) as b:
        a.step()
        b.step()
        with pytest.raises(dcone.DconeError, match="R_p"):
            b.step_to(1e3)
        while not a.done:
            ra = a.step()
            rb = b.step_to(ra["d"])
            for c in a.columns:
                if c not in ("seconds", "eps"):
                    assert np.array_equal(ra[c], rb[c], equal_nan=True), c
        down = b.step_to(0.0)
        assert b.done and b.step_index == b.last_step + 1
        assert down["converged"] == 1 and down["stable"] == 1
        assert down["n_contact"] == 0 and down["n_cones"] == 0
        n_free = int((~b.clamped).sum())
        ftol = dcone.read_run(small_run).params["ftol"]   # the same case, resolved
        assert abs(down["force"]) <= n_free * ftol
