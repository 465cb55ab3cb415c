"""Compare two results trees of the same config, number by number: is the behaviour unchanged?

    python benchmarks/compare_results.py OLD/results NEW/results [--rtol 0] [--quiet]

Same config, same seeds: the two trees must hold the same numbers, whatever differs between the
runs that made them (the code, in a refactor; the machine or the scheduler, as in a local run
against a SLURM run, tests/slurm/run_slurm_test.sh). What is compared, by file type:

- every file: present in both trees and non-empty;
- netCDF (runs, datasets, fits, hydrodynamic solutions): every variable's dims and values (NaN
  equals NaN) and every attribute, global and per variable, in every group (JSON-valued
  attributes after dropping the keys below);
- CSV/TSV tables: the same columns, each value by value;
- JSON: equal after dropping the keys below;
- Markdown reports: line by line (a table's rows in any order), with the numbers masked in lines
  that speak of time or the machine, the columns of a table that measure them left out, and each
  tree's own folder written ``<results>``;
- figures (they embed timestamps), logs and benchmarks (they measure the machine), HTML and
  plain text: presence and size only; any other file byte by byte.

Everywhere, names of quantities that measure the machine, the clock or the invocation (CPU and
wall time, rates per second, dates, hosts, versions, commands, input paths) are left out and
listed as not compared, never reported as equal. ``--rtol`` compares floating-point values to a
relative tolerance (default 0: bit for bit). Exit status 0 when everything compared agrees, 1
otherwise (each difference printed), 2 when a tree is missing.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

# Names of quantities that depend on the machine, the clock or the invocation.
MACHINE = re.compile(
    r"seconds?($|_)|(cpu|wall)_?time|walltime|time_s($|_)|rate_per|per_cpu|per_s($|_)|(^|_)cpu(_|$)|(^|_)wall_s(_|$)|"
    r"(^|_)(elapsed|runtime|run_time|solve_time|hostname|host|created|command|timestamp|date|pid|"
    r"version|git|python|numba|platform|checkpoint|progress|resumed)(_|$)|"
    r"^md_run$|(^|_)path$|^(source_)?files?$",  # where an input file lay: the trees sit in different folders
    re.IGNORECASE,
)
# Lines of a Markdown report whose numbers measure the machine or the clock.
MARKDOWN_TIMELIKE = re.compile(r"cpu|wall|second|time|elapsed|created|date|utc|host|version|command|rate", re.I)
_NUMBER = re.compile(r"[-+]?\d[\d.eE+-]*")
SIZE_ONLY_SUFFIXES = {".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".log", ".txt", ".html"}
SIZE_ONLY_DIRS = {"logs", "benchmarks", "log", "benchmark"}


def machine_name(name) -> bool:
    """True for the name of a quantity that measures the machine, the clock or the invocation. A
    report's column header ("engine CPU s") is read as the identifier it would be (engine_cpu_s)."""
    return bool(MACHINE.search(re.sub(r"[^0-9A-Za-z.%]+", "_", str(name).strip())))


def same_values(a, b, rtol=0.0) -> bool:
    """Arrays (or scalars) equal in shape and value: floats to ``rtol`` (0: exactly), NaN equal to NaN."""
    import numpy as np

    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    if a.dtype.kind in "fc" or b.dtype.kind in "fc":
        try:
            return bool(np.allclose(a, b, rtol=rtol, atol=0.0, equal_nan=True))
        except TypeError:
            return False
    try:
        return bool(np.array_equal(a, b))
    except TypeError:
        return False


def _strip_json(x):
    if isinstance(x, dict):
        return {k: _strip_json(v) for k, v in x.items() if not machine_name(k)}
    if isinstance(x, list):
        return [_strip_json(v) for v in x]
    if isinstance(x, float) and math.isnan(x):
        return "NaN"
    return x


def _same_attr(a, b, rtol) -> bool:
    if isinstance(a, str) and isinstance(b, str):
        if a[:1] in "{[" and b[:1] in "{[":  # JSON-valued attributes (solver diagnostics) may hold timings
            try:
                return _strip_json(json.loads(a)) == _strip_json(json.loads(b))
            except ValueError:
                pass
        return a == b
    return same_values(a, b, rtol)


def compare_netcdf(ref: Path, other: Path, rtol=0.0) -> tuple[list[str], list[str]]:
    """(differences, names not compared) between two netCDF files, groups included."""
    import netCDF4
    import numpy as np

    diffs: list[str] = []
    skipped: list[str] = []

    def attrs(a, b, where):
        for name in sorted(set(a.ncattrs()) | set(b.ncattrs())):
            if machine_name(name):
                skipped.append(f"{where}@{name}")
            elif name not in a.ncattrs() or name not in b.ncattrs():
                diffs.append(f"attribute {where}@{name} only in one file")
            elif not _same_attr(a.getncattr(name), b.getncattr(name), rtol):
                diffs.append(f"attribute {where}@{name}: {str(a.getncattr(name))[:60]!r} -> "
                             f"{str(b.getncattr(name))[:60]!r}")

    def walk(ga, gb, prefix=""):
        attrs(ga, gb, prefix)
        va, vb = ga.variables, gb.variables
        for name in sorted(set(va) | set(vb)):
            if machine_name(name):
                skipped.append(prefix + name)
                continue
            if name not in va or name not in vb:
                diffs.append(f"variable {prefix}{name} only in one file")
                continue
            xa, xb = va[name], vb[name]
            if xa.dimensions != xb.dimensions or xa.shape != xb.shape:
                diffs.append(f"variable {prefix}{name}: dims {xa.dimensions}{xa.shape} -> {xb.dimensions}{xb.shape}")
                continue
            a = np.ma.filled(xa[...], np.nan) if np.issubdtype(xa.dtype, np.floating) else xa[...]
            b = np.ma.filled(xb[...], np.nan) if np.issubdtype(xb.dtype, np.floating) else xb[...]
            if not same_values(a, b, rtol):
                detail = ""
                a_, b_ = np.asarray(a), np.asarray(b)
                if a_.dtype.kind in "fiu" and b_.dtype.kind in "fiu":
                    with np.errstate(invalid="ignore"):
                        detail = f" (max |diff| {np.nanmax(np.abs(a_.astype(float) - b_.astype(float))):.3g})"
                diffs.append(f"variable {prefix}{name} values differ{detail}")
            attrs(xa, xb, prefix + name)
        for g in sorted(set(ga.groups) | set(gb.groups)):
            if g not in ga.groups or g not in gb.groups:
                diffs.append(f"group {prefix}{g} only in one file")
            else:
                walk(ga.groups[g], gb.groups[g], f"{prefix}{g}/")

    with netCDF4.Dataset(ref) as da, netCDF4.Dataset(other) as db:
        walk(da, db)
    return diffs, skipped


def compare_table(ref: Path, other: Path, rtol=0.0) -> tuple[list[str], list[str]]:
    """(differences, columns not compared) between two CSV or TSV tables."""
    import pandas as pd

    sep = "\t" if ref.suffix == ".tsv" else ","
    a, b = pd.read_csv(ref, sep=sep), pd.read_csv(other, sep=sep)
    skipped = sorted({str(c) for c in list(a.columns) + list(b.columns) if machine_name(c)})
    ca = [c for c in a.columns if not machine_name(c)]
    cb = [c for c in b.columns if not machine_name(c)]
    if ca != cb:
        return [f"columns differ: {ca} -> {cb}"], skipped
    if len(a) != len(b):
        return [f"{len(a)} rows -> {len(b)} rows"], skipped
    diffs = []
    for c in ca:
        if a[c].dtype.kind in "fiu" and b[c].dtype.kind in "fiu":
            same = same_values(a[c].to_numpy(float), b[c].to_numpy(float), rtol)
        else:
            same = a[c].astype(str).equals(b[c].astype(str))
        if not same:
            diffs.append(f"column {c!r} differs")
    return diffs, skipped


def compare_json(ref: Path, other: Path) -> tuple[list[str], list[str]]:
    a = _strip_json(json.loads(ref.read_text()))
    b = _strip_json(json.loads(other.read_text()))
    return ([] if a == b else ["contents differ (after dropping timing keys)"]), []


def _cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _report_lines(path: Path, root: Path):
    """The report's lines as compared: a table's rows in sorted order (a report may rank them by what
    they cost, which the machine sets), without its machine columns."""
    folders = sorted({str(root), str(root.resolve())}, key=len, reverse=True)
    keep = None  # in a table: the columns that do not measure the machine
    rows: list[str] = []
    for line in path.read_text().splitlines():
        for folder in folders:
            line = line.replace(folder, "<results>")
        if not line.startswith("|"):
            yield from sorted(rows)
            keep, rows = None, []
            yield _NUMBER.sub("#", line) if MARKDOWN_TIMELIKE.search(line) else line
            continue
        cells = _cells(line)
        if keep is None:  # the header
            keep = [i for i, name in enumerate(cells) if not machine_name(name)]
            yield "| " + " | ".join(cells[i] for i in keep) + " |"
        else:
            rows.append("| " + " | ".join(cells[i] for i in keep if i < len(cells)) + " |")
    yield from sorted(rows)


def compare_markdown(ref: Path, other: Path, ref_root: Path, other_root: Path) -> tuple[list[str], list[str]]:
    """The first differing line of two reports (numbers masked where a line speaks of time)."""
    a, b = list(_report_lines(ref, ref_root)), list(_report_lines(other, other_root))
    if a == b:
        return [], []
    first = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
    show = lambda lines: repr(lines[first].strip()[:80]) if first < len(lines) else "<end>"  # noqa: E731
    return [f"line {first + 1}: {show(a)} -> {show(b)}"], []


def files_of(root: Path) -> set[Path]:
    return {p.relative_to(root) for p in root.rglob("*") if p.is_file() and not p.name.startswith(".")}


def size_only(rel: Path) -> bool:
    return rel.suffix.lower() in SIZE_ONLY_SUFFIXES or any(part in SIZE_ONLY_DIRS for part in rel.parts[:-1])


def compare_file(rel: Path, ref_root: Path, other_root: Path, rtol=0.0) -> tuple[list[str], list[str]]:
    """(differences, names not compared) of one file present in both trees."""
    a, b = ref_root / rel, other_root / rel
    try:
        if rel.suffix == ".nc":
            return compare_netcdf(a, b, rtol)
        if rel.suffix in (".csv", ".tsv"):
            return compare_table(a, b, rtol)
        if rel.suffix == ".json":
            return compare_json(a, b)
        if rel.suffix == ".md":
            return compare_markdown(a, b, ref_root, other_root)
        return ([] if a.read_bytes() == b.read_bytes() else ["bytes differ"]), []
    except Exception as exc:  # a file one side cannot read is a difference, not a crash
        return [f"could not compare: {type(exc).__name__}: {exc}"], []


def compare_trees(ref: Path, other: Path, rtol=0.0, quiet=False, out=print) -> int:
    """Print every difference between the trees ``ref`` and ``other`` and a summary; the number of
    differences (files on one side only and empty files included)."""
    fa, fb = files_of(ref), files_of(other)
    problems = [f"{p}: only in {ref}" for p in sorted(fa - fb)] + [f"{p}: only in {other}" for p in sorted(fb - fa)]
    counts = {"compared": 0, "size-only": 0}
    for rel in sorted(fa & fb):
        problems += [f"{f}: empty" for f in (ref / rel, other / rel) if f.stat().st_size == 0]
        if size_only(rel):
            counts["size-only"] += 1
            continue
        diffs, skipped = compare_file(rel, ref, other, rtol)
        counts["compared"] += 1
        problems += [f"{rel}: {d}" for d in diffs]
        if skipped and not quiet:
            out(f"{rel}: not compared (machine, clock or invocation): {', '.join(sorted(set(skipped)))}")
    for p in problems:
        out(f"DIFF {p}")
    out(f"compare_results: {len(fa & fb)} files in both; {counts['compared']} compared value by value, "
        f"{counts['size-only']} checked for presence and size only; {len(problems)} differences")
    return len(problems)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference", type=Path, help="the results tree to compare against (OLD, or the local run)")
    ap.add_argument("other", type=Path, help="the results tree to check (NEW, or the SLURM run)")
    ap.add_argument("--rtol", type=float, default=0.0,
                    help="relative tolerance for floating-point values (default 0: bit for bit)")
    ap.add_argument("--quiet", action="store_true", help="print only differences and the summary")
    args = ap.parse_args(argv)
    for root in (args.reference, args.other):
        if not root.is_dir():
            print(f"compare_results: {root} is not a directory", file=sys.stderr)
            return 2
    return 1 if compare_trees(args.reference, args.other, args.rtol, args.quiet) else 0


if __name__ == "__main__":
    sys.exit(main())
