#!/usr/bin/env python3
"""Compare the results trees of two workflow runs (e.g. local vs SLURM).

    python tests/slurm/compare_runs.py REFERENCE_RESULTS OTHER_RESULTS

Same seeds must give the same bits, wherever the workflow ran.  What is
compared, by file type:

- every file: present in both trees and non-empty;
- ``.nc``: every variable's values exactly (NaN equal to NaN), its dims, and
  every attribute (global and per variable) except those that record the
  machine, the clock or the command line (``NONDETERMINISTIC``);
- ``.csv``/``.tsv`` (outside benchmarks/ and logs/): every column exactly,
  except columns named like the non-deterministic attributes;
- ``.json``: equal after dropping keys named like them;
- figures (png, pdf, svg) and logs/benchmarks: presence and size > 0 only,
  since they embed timestamps or measured CPU time.

Exit status 0 when everything checked agrees, 1 otherwise (each difference is
printed).  Timing quantities (CPU/wall seconds and anything derived from
them, like the error-vs-time study's time axis) legitimately differ between
runs and are reported as skipped, never as equal.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

# Names of quantities that depend on the machine, the clock or the invocation.
NONDETERMINISTIC = re.compile(
    r"seconds?($|_)|(cpu|wall)_?time|walltime|"
    r"(^|_)(elapsed|runtime|run_time|solve_time|hostname|host|created|command|timestamp|date|pid)(_|$)|"
    # where an input file lay: the two runs sit in different folders
    r"^md_run$|(^|_)path$",
    re.IGNORECASE,
)
SIZE_ONLY_SUFFIXES = {".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".log", ".txt", ".html"}
SIZE_ONLY_DIRS = {"logs", "benchmarks", "log", "benchmark"}


def _skip_name(name: str) -> bool:
    return bool(NONDETERMINISTIC.search(name))


def _attrs_equal(a, b) -> bool:
    import numpy as np

    if isinstance(a, str) and isinstance(b, str) and a[:1] in "{[" and b[:1] in "{[":
        # JSON-valued attributes (e.g. solver diagnostics) may carry timings inside
        try:
            return _strip_json(json.loads(a)) == _strip_json(json.loads(b))
        except ValueError:
            pass
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True))
    except TypeError:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))


def compare_netcdf(ref: Path, other: Path) -> tuple[list[str], list[str]]:
    """Return (differences, skipped names) between two netCDF files."""
    import netCDF4
    import numpy as np

    diffs: list[str] = []
    skipped: list[str] = []

    def walk(ga, gb, prefix=""):
        for name in sorted(set(ga.ncattrs()) | set(gb.ncattrs())):
            if _skip_name(name):
                skipped.append(f"{prefix}@{name}")
                continue
            if name not in ga.ncattrs() or name not in gb.ncattrs():
                diffs.append(f"global attribute {prefix}@{name} only in one file")
            elif not _attrs_equal(ga.getncattr(name), gb.getncattr(name)):
                diffs.append(f"global attribute {prefix}@{name}: {ga.getncattr(name)!r} != {gb.getncattr(name)!r}")
        va, vb = ga.variables, gb.variables
        for name in sorted(set(va) | set(vb)):
            if name not in va or name not in vb:
                diffs.append(f"variable {prefix}{name} only in one file")
                continue
            if _skip_name(name):
                skipped.append(prefix + name)
                continue
            xa, xb = va[name], vb[name]
            if xa.dimensions != xb.dimensions or xa.shape != xb.shape:
                diffs.append(f"variable {prefix}{name}: dims {xa.dimensions}{xa.shape} != {xb.dimensions}{xb.shape}")
                continue
            a = np.ma.filled(xa[...], np.nan) if np.issubdtype(xa.dtype, np.floating) else xa[...]
            b = np.ma.filled(xb[...], np.nan) if np.issubdtype(xb.dtype, np.floating) else xb[...]
            try:
                same = np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
            except TypeError:
                same = np.array_equal(np.asarray(a), np.asarray(b))
            if not same:
                a_, b_ = np.asarray(a), np.asarray(b)
                detail = ""
                if np.issubdtype(a_.dtype, np.number):
                    with np.errstate(invalid="ignore"):
                        detail = f" (max |diff| {np.nanmax(np.abs(a_.astype(float) - b_.astype(float))):.3g})"
                diffs.append(f"variable {prefix}{name} values differ{detail}")
            for attr in sorted(set(xa.ncattrs()) | set(xb.ncattrs())):
                if _skip_name(attr):
                    continue
                if attr not in xa.ncattrs() or attr not in xb.ncattrs():
                    diffs.append(f"attribute {prefix}{name}@{attr} only in one file")
                elif not _attrs_equal(xa.getncattr(attr), xb.getncattr(attr)):
                    diffs.append(f"attribute {prefix}{name}@{attr} differs")
        for g in sorted(set(ga.groups) | set(gb.groups)):
            if g not in ga.groups or g not in gb.groups:
                diffs.append(f"group {prefix}{g} only in one file")
            else:
                walk(ga.groups[g], gb.groups[g], f"{prefix}{g}/")

    with netCDF4.Dataset(ref) as da, netCDF4.Dataset(other) as db:
        walk(da, db)
    return diffs, skipped


def compare_table(ref: Path, other: Path) -> tuple[list[str], list[str]]:
    import pandas as pd

    sep = "\t" if ref.suffix == ".tsv" else ","
    a = pd.read_csv(ref, sep=sep, comment=None)
    b = pd.read_csv(other, sep=sep, comment=None)
    diffs, skipped = [], []
    if list(a.columns) != list(b.columns):
        return [f"columns differ: {list(a.columns)} != {list(b.columns)}"], skipped
    if len(a) != len(b):
        return [f"row count {len(a)} != {len(b)}"], skipped
    for col in a.columns:
        if _skip_name(str(col)):
            skipped.append(str(col))
            continue
        if not a[col].equals(b[col]):
            diffs.append(f"column {col!r} differs")
    return diffs, skipped


def _strip_json(x):
    if isinstance(x, dict):
        return {k: _strip_json(v) for k, v in x.items() if not _skip_name(str(k))}
    if isinstance(x, list):
        return [_strip_json(v) for v in x]
    if isinstance(x, float) and math.isnan(x):
        return "NaN"
    return x


def compare_json(ref: Path, other: Path) -> tuple[list[str], list[str]]:
    a = _strip_json(json.loads(ref.read_text()))
    b = _strip_json(json.loads(other.read_text()))
    return ([] if a == b else ["contents differ (after dropping timing keys)"]), []


def files_of(root: Path) -> set[Path]:
    return {p.relative_to(root) for p in root.rglob("*") if p.is_file() and not p.name.startswith(".")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference", type=Path)
    ap.add_argument("other", type=Path)
    ap.add_argument("--quiet", action="store_true", help="print only differences and the summary")
    args = ap.parse_args(argv)

    for root in (args.reference, args.other):
        if not root.is_dir():
            print(f"compare_runs: {root} is not a directory", file=sys.stderr)
            return 2

    fa, fb = files_of(args.reference), files_of(args.other)
    problems: list[str] = []
    for p in sorted(fa - fb):
        problems.append(f"{p}: only in {args.reference}")
    for p in sorted(fb - fa):
        problems.append(f"{p}: only in {args.other}")

    counts = {"exact": 0, "size-only": 0}
    for rel in sorted(fa & fb):
        a, b = args.reference / rel, args.other / rel
        for f in (a, b):
            if f.stat().st_size == 0:
                problems.append(f"{f}: empty")
        size_only = rel.suffix.lower() in SIZE_ONLY_SUFFIXES or any(part in SIZE_ONLY_DIRS for part in rel.parts[:-1])
        if size_only:
            counts["size-only"] += 1
            continue
        try:
            if rel.suffix == ".nc":
                diffs, skipped = compare_netcdf(a, b)
            elif rel.suffix in (".csv", ".tsv"):
                diffs, skipped = compare_table(a, b)
            elif rel.suffix == ".json":
                diffs, skipped = compare_json(a, b)
            else:
                diffs, skipped = ([] if a.read_bytes() == b.read_bytes() else ["bytes differ"]), []
        except Exception as exc:  # a file one side cannot read is a difference, not a crash
            diffs, skipped = [f"could not compare: {type(exc).__name__}: {exc}"], []
        counts["exact"] += 1
        problems.extend(f"{rel}: {d}" for d in diffs)
        if skipped and not args.quiet:
            print(f"{rel}: not compared (timing/provenance): {', '.join(sorted(set(skipped)))}")

    for p in problems:
        print(f"DIFF {p}")
    print(
        f"compare_runs: {len(fa & fb)} files in both; {counts['exact']} compared value by value, "
        f"{counts['size-only']} checked for presence and size only; {len(problems)} differences"
    )
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
