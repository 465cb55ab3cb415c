#!/usr/bin/env python3
"""Size the SLURM profile from the benchmark files a workflow run wrote.

    python tools/slurm/size_from_benchmarks.py [--results results] \
        [--configfile config/paper.yaml] [--target-minutes 30] [--write profiles/slurm/config.yaml]

Reads ``RESULTS/benchmarks/<rule>/*.tsv`` (Snakemake's ``benchmark:`` files:
wall seconds ``s`` and peak resident memory ``max_rss`` in MB) and, for the MD
rules ``run_<scene>``, the run files ``RESULTS/runs/<scene>/<stem>.nc`` (their
``collisions`` and ``cpu_seconds`` attributes). From them:

- the engine's speed per scene (collisions per CPU second; the slowest run
  counts) and the start-up cost of a run (wall seconds minus CPU seconds:
  interpreter, imports, numba loading or compiling);
- ``mem_mb`` for every rule that goes to SLURM: peak RSS times ``--mem-factor``
  plus ``--mem-margin`` MB; for MD rules a line in N (``wildcards.N``) fitted
  to the runs' peaks, so the paper's N = 40000 gets its own request (only when
  the benchmarks hold runs of at least two N; otherwise the rule's own request,
  1000 MB + N/10, stays);
- ``runtime`` (minutes) for the non-MD rules that go to SLURM (the slowest
  measured wall time times ``--time-factor`` plus 5 minutes). The MD rules'
  runtime stays the workflow's own estimate (collisions of the run /
  ``budget.collisions_per_cpu_second`` times ``budget.runtime_safety_factor``):
  this tool prints the measured speed to put into that config key;
- MD groups for the target config (``--configfile``): a scene whose predicted
  run lasts less than half of ``--target-minutes`` is grouped, with as many
  runs per SLURM job as fit in ``--target-minutes``.

With ``--write PROFILE`` the block between the ``# >>> sized from benchmarks``
and ``# <<< sized from benchmarks`` lines of the profile is replaced; without
it the block is printed. Failure modes: no benchmark files (exit 2); a run
file missing or without ``cpu_seconds`` (that run is left out of the speed
estimate, with a warning).
"""
from __future__ import annotations

import argparse
import csv
import math
import statistics
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "scripts"))

# Rules that run on the submit host (localrules in the workflow): not sized.
LOCAL_PREFIXES = ("collect_", "table_", "plot_", "fit_", "error_vs_time_md", "fig", "all")
BEGIN, END = "# >>> sized from benchmarks", "# <<< sized from benchmarks"


def read_benchmarks(bench_dir: Path) -> dict[str, dict[str, dict[str, float]]]:
    """{rule: {stem: {"s": wall seconds, "max_rss": MB}}}, the slowest repeat of each file."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for tsv in sorted(bench_dir.glob("*/*.tsv")):
        rows = list(csv.DictReader(tsv.open(), delimiter="\t"))
        if not rows:
            continue

        def num(row, key):
            try:
                return float(row.get(key, "nan"))
            except ValueError:
                return float("nan")

        out.setdefault(tsv.parent.name, {})[tsv.stem] = {
            "s": max(num(r, "s") for r in rows),
            "max_rss": max(num(r, "max_rss") for r in rows),
        }
    return out


def run_attrs(path: Path) -> dict | None:
    try:
        import netCDF4

        with netCDF4.Dataset(path) as ds:
            return {k: ds.getncattr(k) for k in ("collisions", "cpu_seconds", "N") if k in ds.ncattrs()}
    except (OSError, ImportError):
        return None


def fit_line(xs, ys):
    """Least-squares y = a + b x; with one distinct x, a = max y and b = 0."""
    if len(set(xs)) < 2:
        return max(ys), 0.0
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    b = max(b, 0.0)
    a = max(y - b * x for x, y in zip(xs, ys))  # the line lies on or above every point
    return a, b


def round_up(x, step):
    return int(math.ceil(x / step) * step)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", type=Path, default=Path("results"), help="results root of a finished run")
    ap.add_argument("--configfile", type=Path, help="config to size MD groups for (e.g. config/paper.yaml)")
    ap.add_argument("--target-minutes", type=float, default=30.0, help="wanted length of a grouped SLURM job")
    ap.add_argument("--mem-factor", type=float, default=1.5)
    ap.add_argument("--mem-margin", type=float, default=300.0, help="MB added to every memory request")
    ap.add_argument("--time-factor", type=float, default=3.0)
    ap.add_argument("--max-components", type=int, default=50)
    ap.add_argument("--write", type=Path, help="profile whose sized block to replace")
    args = ap.parse_args(argv)

    bench = read_benchmarks(args.results / "benchmarks")
    if not bench:
        print(f"no benchmark files under {args.results / 'benchmarks'}", file=sys.stderr)
        return 2

    report: list[str] = []
    set_resources: dict[str, dict[str, object]] = {}
    rates: dict[str, float] = {}
    overhead: dict[str, float] = {}
    for rule, stems in sorted(bench.items()):
        if rule.startswith(LOCAL_PREFIXES):
            continue
        if rule.startswith("run_"):
            scene = rule[len("run_"):]
            ns, rss, scene_rates, scene_over = [], [], [], []
            for stem, b in stems.items():
                attrs = run_attrs(args.results / "runs" / scene / f"{stem}.nc")
                if not attrs or "cpu_seconds" not in attrs or "collisions" not in attrs:
                    print(f"warning: no cpu_seconds/collisions for {rule}/{stem}: left out", file=sys.stderr)
                    continue
                ns.append(int(attrs["N"]))
                rss.append(b["max_rss"])
                cpu = float(attrs["cpu_seconds"])
                if cpu > 0:
                    scene_rates.append(float(attrs["collisions"]) / cpu)
                scene_over.append(max(0.0, b["s"] - cpu))
            if not ns:
                continue
            if len(set(ns)) >= 2:
                a, bslope = fit_line(ns, rss)
                a_req = round_up(a * args.mem_factor + args.mem_margin, 100)
                b_req = bslope * args.mem_factor
                set_resources[rule] = {"mem_mb": f'"{a_req} + int({b_req:.4g} * int(wildcards.N))"'}
            else:
                # One N only: no slope to extrapolate to other sizes; keep the rule's own request.
                report.append(f"{rule}: runs of one N only ({ns[0]}): mem_mb left to the rule")
            cold = 0
            if scene_rates:
                # A run that compiled the numba kernels (cold cache) spends most of its CPU
                # time compiling: its "speed" says nothing about the engine. Leave out runs
                # ten times slower than the fastest of the scene.
                fastest = max(scene_rates)
                warm = [r for r in scene_rates if r >= 0.1 * fastest]
                cold = len(scene_rates) - len(warm)
                scene_rates = warm
                rates[scene] = min(scene_rates)
            overhead[scene] = max(scene_over) if scene_over else 0.0
            report.append(
                f"{rule}: {len(ns)} runs, N {min(ns)}-{max(ns)}, peak RSS {max(rss):.0f} MB, "
                f"speed {min(scene_rates):.3g}-{max(scene_rates):.3g} collisions/CPU s"
                f"{f' ({cold} cold-cache runs left out)' if cold else ''}, start-up <= {overhead[scene]:.1f} s"
                if scene_rates else f"{rule}: {len(ns)} runs, peak RSS {max(rss):.0f} MB"
            )
        else:
            s = max(b["s"] for b in stems.values())
            rss = max(b["max_rss"] for b in stems.values())
            set_resources[rule] = {
                "runtime": int(math.ceil(s * args.time_factor / 60.0)) + 5,
                "mem_mb": round_up(rss * args.mem_factor + args.mem_margin, 100),
            }
            report.append(f"{rule}: {len(stems)} jobs, slowest {s:.1f} s, peak RSS {rss:.0f} MB")

    groups: dict[str, str] = {}
    components: dict[str, int] = {}
    if rates:
        slowest = min(rates.values())
        report.append(
            f"engine speed: slowest scene {min(rates, key=rates.get)} at {slowest:.3g} collisions/CPU s "
            f"-> budget.collisions_per_cpu_second: {float(f'{slowest:.2g}'):.2g} (the MD rules' runtime request)"
        )
    if args.configfile and rates:
        from granular.workflow import configs, sweep

        config = configs.load(str(args.configfile))  # with its extends: chain
        for scene in sweep.PATTERNS:
            rule = f"run_{scene}"
            if scene not in rates:
                continue
            wcs = sweep.runs(config, scene)
            if not wcs:
                continue
            minutes = max((sweep.collisions(config, scene, wc, cap=True) / rates[scene] + overhead[scene]) / 60.0 for wc in wcs)
            line = f"{args.configfile}: {scene}: {len(wcs)} runs, predicted <= {minutes:.1f} min each"
            if minutes < args.target_minutes / 2:
                k = int(min(args.max_components, max(2, args.target_minutes // max(minutes, 1e-3)), len(wcs)))
                if k >= 2:
                    groups[rule] = f"md_{scene}"
                    components[f"md_{scene}"] = k
                    line += f" -> grouped, {k} runs per SLURM job"
            report.append(line)

    # Each Leidenfrost run and its hydrodynamic solution share one SLURM job.
    groups.setdefault("run_leidenfrost", "leidenfrost")
    groups["solve_leidenfrost"] = groups["run_leidenfrost"]

    block = [BEGIN]
    block.append(f"# Written by tools/slurm/size_from_benchmarks.py from {args.results}/benchmarks")
    if args.configfile:
        block.append(f"# (groups sized for {args.configfile}, about {args.target_minutes:g} min per grouped job).")
    block += [f"#   {line}" for line in report]
    if set_resources:
        block.append("set-resources:")
    for rule, res in sorted(set_resources.items()):
        block.append(f"  {rule}:")
        block += [f"    {k}: {v}" for k, v in res.items()]
    if groups:
        block.append("groups:")
        block += [f"  {r}: {g}" for r, g in sorted(groups.items())]
        block.append("group-components:")
        block += [f"  {g}: {k}" for g, k in sorted(components.items())]
    block.append(END)
    text = "\n".join(block) + "\n"

    if args.write:
        prof = args.write.read_text()
        if BEGIN not in prof or END not in prof:
            print(f"{args.write} has no '{BEGIN}' ... '{END}' block", file=sys.stderr)
            return 2
        head, rest = prof.split(BEGIN, 1)
        tail = rest.split(END, 1)[1].lstrip("\n")
        args.write.write_text(head + text + tail)
        print(f"wrote the sized block of {args.write}")
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
