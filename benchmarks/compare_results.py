"""Compare two results trees of the same config: is the behaviour unchanged?

    python benchmarks/compare_results.py OLD/results NEW/results [--rtol 0]

A refactor must leave every number the workflow computes unchanged for a fixed seed. Run
times cannot be unchanged, so this tool compares what does not depend on the clock:

- netCDF files (runs, datasets, fits, hydrodynamic solutions): every data variable and
  coordinate, value by value (NaN equals NaN); attributes only where they are not
  provenance (version, host, dates, CPU and wall times);
- CSV tables: every column whose name does not say it holds a time or a rate;
- Markdown reports: line by line after removing numbers in lines that talk about time;
- figures are not compared (the error-against-run-time figure has CPU time on an axis, and
  the others follow from the datasets compared above).

Prints one line per differing file and a summary; exit status 1 when anything differs or a
file exists on one side only.
"""
from __future__ import annotations

import argparse
import os
import re
import sys

import numpy as np
import pandas as pd
import xarray as xr

# Names of values that measure the machine, not the physics.
TIMELIKE = re.compile(r"(cpu|wall|time_s|seconds|runtime|rate_per|per_cpu|per_s\b|elapsed|"
                      r"created|date|host|version|git|python|numba|platform|command|"
                      r"checkpoint|progress|resumed)", re.I)
TIME_COORDS = re.compile(r"^(cpu|wall)", re.I)


def _walk(root):
    out = {}
    for base, _dirs, files in os.walk(root):
        rel = os.path.relpath(base, root)
        if rel.split(os.sep)[0] in ("logs", "benchmarks", "figures"):
            continue
        for name in files:
            if name.endswith((".nc", ".csv", ".md")):
                out[os.path.normpath(os.path.join(rel, name))] = os.path.join(base, name)
    return out


def _same_array(a, b, rtol):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    if a.dtype.kind in "fc" or b.dtype.kind in "fc":
        return bool(np.allclose(a, b, rtol=rtol, atol=0.0, equal_nan=True))
    return bool(np.array_equal(a, b))


def compare_netcdf(old, new, rtol):
    problems = []
    with xr.open_dataset(old, decode_times=False) as a, xr.open_dataset(new, decode_times=False) as b:
        names = set(a.variables) | set(b.variables)
        for name in sorted(names):
            if TIME_COORDS.search(name) or TIMELIKE.search(name):
                continue
            if name not in a.variables or name not in b.variables:
                problems.append(f"variable {name} on one side only")
            elif not _same_array(a[name].values, b[name].values, rtol):
                problems.append(f"variable {name} differs")
        for key in sorted(set(a.attrs) | set(b.attrs)):
            if TIMELIKE.search(key):
                continue
            va, vb = a.attrs.get(key), b.attrs.get(key)
            if isinstance(va, (np.ndarray, list)) or isinstance(vb, (np.ndarray, list)):
                same = va is not None and vb is not None and _same_array(va, vb, rtol)
            else:
                same = va == vb or (isinstance(va, float) and isinstance(vb, float)
                                    and np.isclose(va, vb, rtol=rtol, atol=0, equal_nan=True))
            if not same:
                problems.append(f"attribute {key}: {str(va)[:60]!r} -> {str(vb)[:60]!r}")
    return problems


def compare_csv(old, new, rtol):
    a, b = pd.read_csv(old), pd.read_csv(new)
    cols = [c for c in a.columns if not TIMELIKE.search(c)]
    problems = [f"column {c} on one side only"
                for c in sorted(set(cols) ^ {c for c in b.columns if not TIMELIKE.search(c)})]
    if len(a) != len(b):
        return problems + [f"{len(a)} rows -> {len(b)} rows"]
    for c in cols:
        if c not in b.columns:
            continue
        if a[c].dtype.kind in "fi" and b[c].dtype.kind in "fi":
            if not _same_array(a[c].to_numpy(float), b[c].to_numpy(float), rtol):
                problems.append(f"column {c} differs")
        elif not a[c].astype(str).equals(b[c].astype(str)):
            problems.append(f"column {c} differs")
    return problems


_NUMBER = re.compile(r"[-+]?\d[\d.eE+-]*")


def _report_lines(path):
    with open(path) as fh:
        for line in fh:
            yield _NUMBER.sub("#", line) if TIMELIKE.search(line) else line


def compare_markdown(old, new):
    a, b = list(_report_lines(old)), list(_report_lines(new))
    if a == b:
        return []
    first = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
    return [f"line {first + 1}: {a[first].strip()[:80] if first < len(a) else '<end>'!r} -> "
            f"{b[first].strip()[:80] if first < len(b) else '<end>'!r}"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rtol", type=float, default=0.0,
                    help="relative tolerance for floating-point values (default 0: bit for bit)")
    args = ap.parse_args(argv)
    old, new = _walk(args.old), _walk(args.new)
    bad = 0
    for rel in sorted(set(old) | set(new)):
        if rel not in old or rel not in new:
            print(f"{rel}: only in {'old' if rel in old else 'new'}")
            bad += 1
            continue
        if rel.endswith(".nc"):
            problems = compare_netcdf(old[rel], new[rel], args.rtol)
        elif rel.endswith(".csv"):
            problems = compare_csv(old[rel], new[rel], args.rtol)
        else:
            problems = compare_markdown(old[rel], new[rel])
        if problems:
            bad += 1
            print(f"{rel}: " + "; ".join(problems[:6]) + (" ..." if len(problems) > 6 else ""))
    print(f"{len(set(old) | set(new))} files compared, {bad} differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
