"""libdcone through ctypes: the binding API of include/dcone/api.h.

The library is found (first that exists) at
  1. $DCONE_LIB (the path of libdcone.so),
  2. next to this package (dcone/libdcone.so.0, dcone/libdcone.so),
  3. the build tree of the repository this package sits in
     (python/dcone/../../build/libdcone.so.0),
  4. the system loader's path (libdcone.so.0: an installed libdcone).
"""
import ctypes
import os
import threading

import numpy as np

DC_ERRLEN = 512
_STATUS = ["DC_OK", "DC_EINVAL", "DC_ENOMEM", "DC_EIO", "DC_ENOCONV", "DC_ENAN",
           "DC_ESOLVER", "DC_EINTR", "DC_EEXIST", "DC_EBUSY"]
MODES = {"new": 0, "force": 1, "resume": 2}


class DconeError(RuntimeError):
    """A libdcone call failed: ``status`` its result code (DC_EINVAL, ...),
    the message the library's."""

    def __init__(self, status, message):
        name = _STATUS[status] if 0 <= status < len(_STATUS) else str(status)
        super().__init__(message)
        self.status = name


def _candidates():
    env = os.environ.get("DCONE_LIB")
    if env:
        return [env]
    here = os.path.dirname(os.path.abspath(__file__))
    build = os.path.join(here, os.pardir, os.pardir, "build")
    return [os.path.join(here, "libdcone.so.0"), os.path.join(here, "libdcone.so"),
            os.path.join(build, "libdcone.so.0"), "libdcone.so.0"]


_lib = None
_lock = threading.Lock()

_P, _I, _D, _S = ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_char_p
_PROTOS = {
    "dc_version": (_S, []),
    "dc_case_new": (_I, [ctypes.POINTER(_P), _S]),
    "dc_case_free": (None, [_P]),
    "dc_case_set": (_I, [_P, _S, _S, _S, _S]),
    "dc_case_load_ini": (_I, [_P, _S, _S]),
    "dc_case_resolve": (_I, [_P, _S]),
    "dc_case_get": (_I, [_P, _S, _S, ctypes.c_size_t, _S]),
    "dc_case_run": (_I, [_P, _S, _I, _S, ctypes.POINTER(_I), ctypes.POINTER(_I), _S]),
    "dc_driver_create": (_I, [ctypes.POINTER(_P), _P, _S]),
    "dc_driver_destroy": (None, [_P]),
    "dc_driver_step": (_I, [_P, _S]),
    "dc_driver_step_to": (_I, [_P, _D, _S]),
    "dc_driver_step_index": (_I, [_P]),
    "dc_driver_last_step": (_I, [_P]),
    "dc_driver_done": (_I, [_P]),
    "dc_driver_value": (_I, [_P, _S, ctypes.POINTER(_D), _S]),
    "dc_driver_column": (_S, [_I]),
    "dc_driver_column_unit": (_S, [_I]),
    "dc_driver_n": (_I, [_P]),
    "dc_driver_reference": (ctypes.POINTER(_D), [_P]),
    "dc_driver_clamped": (ctypes.POINTER(ctypes.c_ubyte), [_P]),
    "dc_driver_bonds": (ctypes.POINTER(_I), [_P, ctypes.POINTER(_I)]),
    "dc_driver_triplets": (ctypes.POINTER(_I), [_P, ctypes.POINTER(_I)]),
    "dc_driver_triangles": (ctypes.POINTER(_I), [_P, ctypes.POINTER(_I), _S]),
    "dc_driver_positions": (ctypes.POINTER(_D), [_P]),
    "dc_driver_forces": (_I, [_P, ctypes.POINTER(_D), ctypes.POINTER(_D), _S]),
    "dc_driver_energy_count": (_I, []),
    "dc_driver_energy_name": (_S, [_I]),
    "dc_driver_cones": (ctypes.POINTER(_D), [_P, ctypes.POINTER(_I)]),
}


def library():
    """The loaded libdcone (ctypes.CDLL); OSError naming every place tried."""
    global _lib
    with _lock:
        if _lib is None:
            tried = []
            for path in _candidates():
                if os.sep in path and not os.path.exists(path):
                    tried.append(f"{path} (absent)")
                    continue
                try:
                    lib = ctypes.CDLL(path)
                except OSError as e:
                    tried.append(f"{path} ({e})")
                    continue
                for name, (res, args) in _PROTOS.items():
                    fn = getattr(lib, name)
                    fn.restype, fn.argtypes = res, args
                _lib = lib
                break
            else:
                raise OSError("libdcone not found; tried " + "; ".join(tried) +
                              " (set DCONE_LIB to the path of libdcone.so)")
    return _lib


def version():
    """The version of the loaded libdcone."""
    return library().dc_version().decode()


def _call(fn, *args):
    err = ctypes.create_string_buffer(DC_ERRLEN)
    rc = fn(*args, err)
    if rc != 0:
        raise DconeError(rc, err.value.decode(errors="replace"))
    return rc


def _text(v):
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return float.__repr__(float(v))   # the shortest text that reads back exactly
    return str(v)


class Case:
    """Parameters: the defaults, then a case file, then keyword values
    (each recorded as coming from ``source``), resolved as by dcone run."""

    def __init__(self, params=None, case=None, source="Python", resolve=True):
        lib = library()
        self._h = _P()
        _call(lib.dc_case_new, ctypes.byref(self._h))
        if case is not None:
            _call(lib.dc_case_load_ini, self._h, os.fsencode(case))
        for k, v in (params or {}).items():
            _call(lib.dc_case_set, self._h, k.encode(), _text(v).encode(), source.encode())
        if resolve:
            _call(lib.dc_case_resolve, self._h)

    def __getitem__(self, key):
        buf = ctypes.create_string_buffer(64)
        _call(library().dc_case_get, self._h, key.encode(), buf, 64)
        return buf.value.decode()

    def close(self):
        if getattr(self, "_h", None):
            library().dc_case_free(self._h)
            self._h = _P()

    __del__ = close


class Experiment:
    """The experiment of a case, step by step, in this process.

    >>> ex = Experiment({"R_p": 6, "R_r": 4, "R_c": 1, "h": 0.05, "steps": 4})
    >>> for row in ex:            # one dict per load step, steps.csv's columns
    ...     print(row["eps"], row["force"], ex.energies["bend"])

    After each step: ``positions`` (n, 3) [mm], ``forces()`` (n, 3) [N]
    and ``energies`` [mJ] at those positions, ``value(name)`` or
    ``row`` (every steps.csv column), ``cones`` (the lifted arcs).
    """

    def __init__(self, params=None, case=None, source="Python"):
        lib = library()
        c = Case(params, case, source)
        self._h = _P()
        try:
            _call(lib.dc_driver_create, ctypes.byref(self._h), c._h)
        finally:
            c.close()
        self.n = lib.dc_driver_n(self._h)
        self.columns = []
        self.units = {}
        i = 0
        while lib.dc_driver_column(i) is not None:
            name = lib.dc_driver_column(i).decode()
            self.columns.append(name)
            self.units[name] = lib.dc_driver_column_unit(i).decode()
            i += 1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        if getattr(self, "_h", None):
            library().dc_driver_destroy(self._h)
            self._h = _P()

    __del__ = close

    # ---- stepping
    @property
    def step_index(self):
        """The step last computed (-1 before the first)."""
        return library().dc_driver_step_index(self._h)

    @property
    def last_step(self):
        return library().dc_driver_last_step(self._h)

    @property
    def done(self):
        return bool(library().dc_driver_done(self._h))

    def step(self):
        """Computes the next load step; returns its row (a dict)."""
        _call(library().dc_driver_step, self._h)
        return self.row

    def step_to(self, d):
        """Computes an equilibrium at the clamp height d [mm] of your
        choosing (eps = d / (R_r - R_c)) as the next step and returns its
        row: quasi-statically, in increments of at most the run's load
        step, each found as a load step is (predictor, snap check,
        stability certificate); the row's solver record sums them.  Quasi-static protocol, after step 0,
        |d| <= R_p; it may go on past the run's last step (unloading,
        cycles, a finer step near a cone)."""
        _call(library().dc_driver_step_to, self._h, float(d))
        return self.row

    def __iter__(self):
        while not self.done:
            yield self.step()

    def value(self, name):
        v = _D()
        _call(library().dc_driver_value, self._h, name.encode(), ctypes.byref(v))
        return v.value

    @property
    def row(self):
        """The last step's steps.csv row: {column: value}."""
        return {c: self.value(c) for c in self.columns}

    # ---- state after a step
    def _array(self, ptr, count, width, dtype):
        return np.ctypeslib.as_array(ptr, shape=(count * width,)).astype(dtype).reshape(count, width)

    @property
    def positions(self):
        """(n, 3) positions [mm] (a copy)."""
        return self._array(library().dc_driver_positions(self._h), self.n, 3, float)

    @property
    def reference(self):
        """(n, 3) reference positions [mm] (the flat sheet, centre at 0)."""
        return self._array(library().dc_driver_reference(self._h), self.n, 3, float)

    @property
    def clamped(self):
        """(n,) bool: the particles the support holds (the clamped disk, the
        pinned circle; the name is the clamp's)."""
        return self._array(library().dc_driver_clamped(self._h), self.n, 1, bool)[:, 0]

    def _indices(self, fn, width, *extra):
        count = _I()
        ptr = fn(self._h, ctypes.byref(count), *extra)
        if not ptr and count.value:
            raise DconeError(2, "the library returned no array")
        if count.value == 0:
            return np.zeros((0, width), dtype=np.int64)
        return self._array(ptr, count.value, width, np.int64)

    @property
    def bonds(self):
        """(nb, 2) particle indices of the stretching bonds."""
        return self._indices(library().dc_driver_bonds, 2)

    @property
    def triplets(self):
        """(nt, 3) bending triplets, the middle particle second."""
        return self._indices(library().dc_driver_triplets, 3)

    @property
    def triangles(self):
        """(ntri, 3) triangles of the reference lattice, counter-clockwise."""
        err = ctypes.create_string_buffer(DC_ERRLEN)
        t = self._indices(library().dc_driver_triangles, 3, err)
        if err.value:
            raise DconeError(2, err.value.decode())
        return t

    def forces(self):
        """(n, 3) forces -dE/dx [N] at the current positions, every particle
        (minus the z sum over the support's, ``clamped``, is the reaction on
        the support); sets
        ``energies``."""
        lib = library()
        f = np.zeros(3 * self.n)
        nt = lib.dc_driver_energy_count()
        e = (_D * (nt + 1))()
        _call(lib.dc_driver_forces, self._h,
              f.ctypes.data_as(ctypes.POINTER(_D)), e)
        names = [lib.dc_driver_energy_name(k).decode() for k in range(nt)]
        self._energies = dict(zip(names + ["total"], e))
        return f.reshape(self.n, 3)

    @property
    def energies(self):
        """{'stretch', 'bend', 'contact', 'total'} [mJ] at the current positions
        (each energy term of the library by name, and the total)."""
        self.forces()
        return self._energies

    @property
    def cones(self):
        """The last step's lifted arcs: a list of dicts (cones.csv's fields)."""
        count = _I()
        ptr = library().dc_driver_cones(self._h, ctypes.byref(count))
        if count.value == 0:
            return []
        a = self._array(ptr, count.value, 6, float)
        keys = ("centre", "half_angle", "lo", "hi", "lift", "major")
        return [dict(zip(keys, r)) | {"major": int(r[5])} for r in a]


def run(params=None, out=None, case=None, force=False, resume=False, command=None,
        source="Python"):
    """Runs the experiment into the run directory out, as `dcone run -o out`
    does (the same library calls, the same files).  params: {key: value};
    case: an INI case file read first; force/resume: --force/--resume (a
    resume takes the parameters of out/case.ini); command: the line log.txt
    records (default: this call); source: where the values came from, for
    case.ini's and log.txt's comments.  Ctrl-C stops the run after the step
    it is in (resume it with resume=True).  Returns the exit status dcone
    run would have (0, or 1 when a step did not converge and on_fail =
    continue); raises DconeError when the run could not be made or failed
    (status DC_ENOCONV: a step did not converge and on_fail = stop),
    KeyboardInterrupt when stopped."""
    if out is None:
        raise ValueError("dcone.run needs out=DIR, the run directory")
    if force and resume:
        raise ValueError("force and resume cannot be used together")
    lib = library()
    out = os.fspath(out)
    if resume:
        c = Case(None, os.path.join(out, "case.ini"), source, resolve=False)
        for k, v in (params or {}).items():
            if c[k] != Case({k: v}, resolve=False)[k]:
                raise DconeError(1, f"cannot resume with {k} = {v}: the run in {out} has "
                                    f"{k} = {c[k]}; a resumed run keeps its parameters")
        _call(lib.dc_case_resolve, c._h)
    else:
        c = Case(params, case, source)
    if command is None:
        command = f"dcone.run(params={params!r}, out={out!r})"
    mode = MODES["resume" if resume else "force" if force else "new"]
    stop, status = _I(0), _I(2)
    err = ctypes.create_string_buffer(DC_ERRLEN)
    result = {}

    def work():
        result["rc"] = lib.dc_case_run(c._h, os.fsencode(out), mode, command.encode(),
                                       ctypes.byref(stop), ctypes.byref(status), err)

    t = threading.Thread(target=work)
    t.start()
    interrupted = False
    while t.is_alive():
        try:
            t.join(0.1)
        except KeyboardInterrupt:
            stop.value = 1
            interrupted = True
    c.close()
    rc = result.get("rc", 1)
    if interrupted or rc == 7:
        raise KeyboardInterrupt(f"{err.value.decode()}; resume with "
                                f"dcone.run(out={out!r}, resume=True)")
    if rc != 0:
        raise DconeError(rc, err.value.decode(errors="replace"))
    return status.value
