# --- what every figure script shares (dcone, src/plot/figscripts/common.py) ---
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def here(*parts):
    """A path relative to this script's directory (or an absolute one)."""
    return os.path.normpath(os.path.join(HERE, *parts))


def read_csv(p):
    """The columns of a CSV file with a header line, as lists (floats where
    the cell is a number, else the text)."""
    cols = {}
    with open(p, newline="") as f:
        r = csv.reader(f)
        names = next(r)
        for n in names:
            cols[n] = []
        for row in r:
            for n, v in zip(names, row):
                try:
                    cols[n].append(float(v))
                except ValueError:
                    cols[n].append(v)
    return cols


def read_dump(p):
    """The atoms of a LAMMPS text dump (a dcone snapshot): {column: array}."""
    with open(p) as f:
        lines = f.read().splitlines()
    i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
    names = lines[i].split()[2:]
    data = np.array([[float(v) for v in l.split()] for l in lines[i + 1:] if l.strip()])
    return {n: data[:, k] for k, n in enumerate(names)}


GREEK = {"a": r"\alpha", "e": r"\epsilon", "f": r"\phi", "h": r"\theta", "n": r"\nu",
         "s": r"\sigma", "w": r"\omega"}


def tex(s):
    """PLplot's text escapes (#gX Greek, #dX#u subscript, #uX#d superscript)
    as matplotlib mathtext."""
    out, i, mode = "", 0, None
    while i < len(s):
        if s.startswith("#g", i) and i + 2 < len(s):
            g = GREEK.get(s[i + 2], s[i + 2])
            out += (g + " ") if mode else ("$" + g + "$")
            i += 3
        elif s.startswith("#d", i) or s.startswith("#u", i):
            if mode is None:
                mode = s[i + 1]
                out += "$_{" if mode == "d" else "$^{"
            else:
                out += "}$"
                mode = None
            i += 2
        else:
            c = s[i]
            out += ("\\" + c) if (mode and c in " _^") else c
            i += 1
    if mode:
        out += "}$"
    return out.replace("$$", "")


def save(fig):
    """NAME.FORMAT beside this script (FORMAT: the first argument, png, pdf
    or svg, else the format dcone wrote), through a temporary file."""
    fmt = sys.argv[1] if len(sys.argv) > 1 else CONFIG["format"]
    if fmt not in ("png", "pdf", "svg"):
        sys.exit("usage: %s [png|pdf|svg]" % sys.argv[0])
    out = here(CONFIG["name"] + "." + fmt)
    tmp = out + ".tmp"
    fig.savefig(tmp, format=fmt, dpi=110, bbox_inches="tight", pad_inches=0.15)
    os.replace(tmp, out)
    print(out)
