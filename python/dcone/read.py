"""Reading run and sweep directories (docs/output.md, docs/sweep.md)."""
import json
import math
import os
import re
from collections.abc import Mapping

import numpy as np

from . import units as U
from ._table import make_table, read_csv

_SNAP = re.compile(r"^step_(\d{6,})\.dump$")
_INI = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(\S+)\s*(?:;\s*([^,]*))?")


class Params(dict):
    """params.json: every resolved parameter under its key (and version,
    n_particles, ...); ``units`` {key: unit} from case.ini's comments."""

    units = {}

    def table(self, pandas=None):
        """The parameters as a table of key, value, unit (one row a key of
        case.ini, in its order)."""
        keys = [k for k in self.units if k in self]
        cols = {"key": np.array(keys, dtype=object),
                "value": np.array([self[k] for k in keys], dtype=object),
                "unit": np.array([self.units[k] for k in keys], dtype=object)}
        return make_table(cols, {"key": "", "value": "", "unit": ""}, pandas)


def _json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)



def read_params(run_dir):
    """params.json as a Params dict, units from case.ini."""
    p = Params(_json(os.path.join(run_dir, "params.json")))
    units = {}
    ini = os.path.join(run_dir, "case.ini")
    if os.path.exists(ini):
        with open(ini, encoding="utf-8") as f:
            for line in f:
                m = _INI.match(line)
                if m:
                    u = (m.group(3) or "").strip()
                    # "-": a pure number; contact_k's is "N/mm | N/mm^1.5"
                    # (Hooke | Hertz: params.json's contact_law says which)
                    units[m.group(1)] = "" if u == "-" else u
    p.units = units
    return p


class Frame:
    """One snapshot: ``data`` a structured array of its atom columns
    (``frame['z']`` one column), ``x`` the positions as an (n, 3) array
    [mm], ``units`` {column: unit}, ``step`` the load step, ``box`` 3x2."""

    def __init__(self, path):
        with open(path, encoding="utf-8") as f:
            head = [f.readline() for _ in range(9)]
        if not head[0].startswith("ITEM: TIMESTEP") or not head[8].startswith("ITEM: ATOMS"):
            raise ValueError(f"{path} is not a dcone snapshot (a LAMMPS text dump)")
        self.path = path
        self.step = int(head[1])
        n = int(head[3])
        self.box = np.array([[float(v) for v in head[k].split()[:2]] for k in (5, 6, 7)])
        names = head[8].split()[2:]
        a = np.loadtxt(path, skiprows=9, ndmin=2)
        if a.shape != (n, len(names)):
            raise ValueError(f"{path}: {a.shape[0]} atom lines of {a.shape[1]} columns, "
                             f"the header says {n} of {len(names)}")
        self.data = np.empty(n, dtype=[(c, int if c in ("id", "type") else float)
                                       for c in names])
        for i, c in enumerate(names):
            self.data[c] = a[:, i]
        self.units = {c: U.SNAPSHOT.get(c, "") for c in names}

    @property
    def x(self):
        return np.column_stack([self.data["x"], self.data["y"], self.data["z"]])

    @property
    def fields(self):
        return list(self.data.dtype.names)

    def __getitem__(self, name):
        return self.data[name]


class Snapshots(Mapping):
    """The snapshots of a run by load step, each read when first asked for
    (``run.snapshots[120]`` is a Frame; ``list(run.snapshots)`` the steps)."""

    def __init__(self, run_dir):
        self.dir = os.path.join(run_dir, "snapshots")
        self._files = {}
        if os.path.isdir(self.dir):
            for name in os.listdir(self.dir):
                m = _SNAP.match(name)
                if m:
                    self._files[int(m.group(1))] = os.path.join(self.dir, name)
        self._cache = {}

    def __getitem__(self, step):
        if step not in self._files:
            raise KeyError(f"no snapshot of step {step} in {self.dir} "
                           f"(there are {sorted(self._files)})")
        if step not in self._cache:
            self._cache[step] = Frame(self._files[step])
        return self._cache[step]

    def __iter__(self):
        return iter(sorted(self._files))

    def __len__(self):
        return len(self._files)


class Run:
    """A run directory.  Attributes:

    params     params.json (a Params dict with .units; .table() a table)
    steps      steps.csv, one row per load step
    cones      cones.csv, one row per lifted arc per step
    events     events.csv, one row per change of the number of cones
    summary    summary.json (a dict; ``summary.units``)
    snapshots  the snapshots by step, loaded lazily (Snapshots)
    profiles   profile(step, 'circ' or 'radial') reads profiles/
    lattice()  bonds, triplets, triangles, reference positions (libdcone)

    Tables are pandas DataFrames (units in ``df.attrs['units']``) or, with
    pandas=False or without pandas, numpy structured arrays (``a.units``).
    """

    def __init__(self, run_dir, pandas=None):
        self.dir = os.fspath(run_dir)
        if not os.path.isfile(os.path.join(self.dir, "params.json")):
            raise FileNotFoundError(f"{self.dir} is not a dcone run directory: "
                                    f"it has no params.json")
        self._pandas = pandas
        self.params = read_params(self.dir)
        self.steps = self._table("steps.csv", U.STEPS)
        if "eps_unstable" not in _names(self.steps):
            # steps.csv of runs from before the column (docs/output.md)
            self.steps = _add_column(self.steps, "eps_unstable", math.nan, pandas)
        self.cones = self._table("cones.csv", U.CONES)
        self.events = self._table("events.csv", U.EVENTS)
        self.summary = Summary(_json(os.path.join(self.dir, "summary.json")))
        self.snapshots = Snapshots(self.dir)
        self._lattice = None

    def _table(self, name, units):
        return read_csv(os.path.join(self.dir, name), units, self._pandas)

    def profile(self, step, kind="circ"):
        """profiles/circ_step_NNNNNN.csv (phi, z) or radial_... (r, z_k0 ...)."""
        if kind not in ("circ", "radial"):
            raise ValueError(f"profile kind {kind!r} is neither 'circ' nor 'radial'")
        path = os.path.join(self.dir, "profiles", f"{kind}_step_{step:06d}.csv")
        u = dict(U.PROFILE_CIRC, r="mm")
        return read_csv(path, {**u, **{f"z_k{k}": "mm" for k in range(12)}}, self._pandas)

    def lattice(self):
        """The sheet of the run's parameters, built by libdcone: a dict of
        'bonds' (nb, 2), 'triplets' (nt, 3), 'triangles' (ntri, 3) 0-based
        particle indices, 'reference' (n, 3) [mm] and 'clamped' (n,) bool (the
        particles the support holds)."""
        if self._lattice is None:
            from .lib import Experiment
            with Experiment(case=os.path.join(self.dir, "case.ini")) as ex:
                self._lattice = {"bonds": ex.bonds, "triplets": ex.triplets,
                                 "triangles": ex.triangles, "reference": ex.reference,
                                 "clamped": ex.clamped}
        return self._lattice

    def __repr__(self):
        return f"<dcone.Run {self.dir!r}: {len(self.steps)} steps>"


class Summary(dict):
    """summary.json as a dict (null as None), with ``units``."""

    units = U.SUMMARY


def _names(t):
    return list(t.columns) if hasattr(t, "columns") else list(t.dtype.names)


def _add_column(t, name, value, use_pandas):
    cols = {c: np.asarray(t[c]) for c in _names(t)}
    n = len(t)
    new = {}
    for c in cols:
        if c == "seconds":
            new[name] = np.full(n, value)
        new[c] = cols[c]
    units = t.attrs["units"] if hasattr(t, "attrs") else t.units
    return make_table(new, {**units, name: U.STEPS.get(name, "")}, use_pandas)


def read_run(run_dir, pandas=None):
    """The run in run_dir (see Run)."""
    return Run(run_dir, pandas=pandas)


class Sweep:
    """A sweep directory: ``table`` (sweep.csv), ``points`` (points.csv),
    ``plan`` (plan.ini's text) and ``run(k)``, point k's Run."""

    def __init__(self, sweep_dir, pandas=None):
        self.dir = os.fspath(sweep_dir)
        self._pandas = pandas
        path = os.path.join(self.dir, "sweep.csv")
        if not os.path.isfile(path):
            raise FileNotFoundError(f"{self.dir} is not a dcone sweep directory: "
                                    f"it has no sweep.csv")
        self.table = read_csv(path, U.SWEEP, pandas)
        self.points = read_csv(os.path.join(self.dir, "points.csv"), {}, pandas)
        plan = os.path.join(self.dir, "plan.ini")
        self.plan = open(plan, encoding="utf-8").read() if os.path.exists(plan) else None

    def run(self, point):
        """Point k's run directory (DIR/pNNNN) as a Run."""
        dirs = {int(p): d for p, d in zip(self.points["point"], self.points["dir"])}
        if point not in dirs:
            raise KeyError(f"no point {point} in {self.dir}/points.csv")
        return Run(os.path.join(self.dir, dirs[point]), pandas=self._pandas)

    def __len__(self):
        return len(self.table)


def read_sweep(sweep_dir, pandas=None):
    """The sweep in sweep_dir (see Sweep)."""
    return Sweep(sweep_dir, pandas=pandas)
