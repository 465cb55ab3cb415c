"""Expand the workflow configuration into MD runs: file names, command-line options, cost.

The one place that knows the names of the run files and of their hydrodynamic
solutions: the Snakefile (rules/common.smk), the validation report's rule and
``scripts/estimate_budget.py`` ask here. A run is identified by its wildcards; the
file name patterns below hold every value that selects a *different* run (nu, g,
N, seed, case, tc). Run lengths and other options are not in the name: when they
change, Snakemake's params trigger reruns the affected runs.

``config`` is the workflow's configuration with the schema's defaults filled in
(``configs.load``, or the Snakefile after its schema validation), so every option
with a default is indexed directly.
"""
from __future__ import annotations

import math
from typing import NamedTuple

PATTERNS = {
    "eos": "runs/eos/nu{nu}_N{N}_s{seed}.nc",
    "eos_walls": "runs/eos_walls/nu{nu}_N{N}_s{seed}.nc",
    "cooling": "runs/cooling/nu{nu}_N{N}_s{seed}.nc",
    "conduction": "runs/conduction/nu{nu}_g{g}_N{N}_s{seed}.nc",
    "leidenfrost": "runs/leidenfrost/{case}_N{N}_tc{tc}_s{seed}.nc",
    "helfand": "runs/helfand/nu{nu}_N{N}_s{seed}.nc",
    # Leidenfrost states along a sweep of F (fixed R, f) or of R (fixed F, f): {sweep} is F or R
    "leidenfrost_sweep": "runs/leidenfrost_sweep/{sweep}{value}_N{N}_s{seed}.nc",
}

#: the hydrodynamic solution of a Leidenfrost run (scripts/solve_leidenfrost.py), named by the run's wildcards
HYDRO_PATTERN = "hydro/{case}_N{N}_tc{tc}_s{seed}.nc"

#: the scenes whose config sections hold sweeps (``runs``)
SWEEP_SCENES = ("eos", "cooling", "conduction", "leidenfrost", "helfand", "leidenfrost_sweep")

#: the scene (``simulate.py SCENE``) of a run kind that is not a scene of its own
SCENE_OF = {"eos_walls": "eos", "leidenfrost_sweep": "leidenfrost"}

#: config section of a run kind that is not a scene of its own (the eos scene with walls)
SECTION = {"eos_walls": "eos"}

#: the Leidenfrost sweeps: the swept parameter and the one held fixed with f
LEIDENFROST_SWEEPS = {"F": "R", "R": "F"}

#: file-name token for a conduction point whose g comes from the hydrostatic gravity rule (docs/conventions.md)
G_RULE = "rule"


class Run(NamedTuple):
    """One MD run of the workflow: its file relative to the results root, the run kind that
    ``cli_options`` takes (a ``PATTERNS`` key), its wildcards, and the restitution coefficient
    that replaces the scene's own (the restitution study's runs) or None."""
    path: str
    kind: str
    wildcards: dict
    r: str | None = None

    @property
    def hydro(self):
        """The file of this Leidenfrost run's hydrodynamic solution (relative to the results root)."""
        if self.kind != "leidenfrost":
            raise ValueError(f"a {self.kind} run has no hydrodynamic solution (only leidenfrost runs do)")
        return HYDRO_PATTERN.format(**self.wildcards)


def seeds_for(config, scene, point):
    """Seeds of one sweep point: the scene's seeds (an eos point's own, ``eos.by_nu[nu].seeds``, where
    given), extended to ``error_vs_time.replicas``
    distinct seeds at the scene's representative point."""
    if scene == "leidenfrost":
        seeds = list(config["leidenfrost"]["cases"][point]["seeds"])
    else:
        # a point of eos.by_nu may have its own seeds (the melting region: the replicas' scatter is the error)
        own = ((config[scene].get("by_nu") or {}).get(point) or {}).get("seeds") if scene == "eos" else None
        seeds = list(own if own is not None else config[scene]["seeds"])
    evt = config["error_vs_time"]
    if evt["points"].get(scene) == point:
        want = replicas_for(config, scene)
        nxt = max(seeds) + 1
        while len(seeds) < want:
            seeds.append(nxt)
            nxt += 1
    return seeds


def representative_sweep_point(config):
    """(sweep, value) when the Leidenfrost representative point of the error-against-time study is a
    sweep point (``error_vs_time.points.leidenfrost: F=0.4``), else None (a case)."""
    point = str(config["error_vs_time"]["points"]["leidenfrost"])
    if "=" not in point:
        return None
    name, _, value = point.partition("=")
    return name.strip(), value.strip()


def sweep_point_seeds(config, name, value):
    """Seeds of one Leidenfrost sweep point: the sweep's, extended to ``error_vs_time.replicas`` at the
    representative point."""
    seeds = list(leidenfrost_sweep(config, name)["seeds"])
    if representative_sweep_point(config) == (name, value):
        want, nxt = replicas_for(config, "leidenfrost"), max(seeds) + 1
        while len(seeds) < want:
            seeds.append(nxt)
            nxt += 1
    return seeds


def representative_records(config, scene):
    """``Run`` records of a scene's representative point (main seed first, then the replicas); a
    Leidenfrost sweep point's are ``leidenfrost_sweep`` runs; [] for a scene without a point."""
    points = config["error_vs_time"]["points"]
    if scene == "ecmc":
        nu = points.get("ecmc")
        return [r for r in ecmc_runs(config) if nu is not None and r["nu"] == nu]
    point = points.get(scene)
    if point is None:
        return []
    if scene == "leidenfrost":
        sp = representative_sweep_point(config)
        if sp is not None:
            return run_records(config, "leidenfrost_sweep", sweep=sp[0], value=sp[1])
        return run_records(config, "leidenfrost", case=point, tc=config["leidenfrost"]["cases"][point]["tc"][0])
    return run_records(config, scene, nu=point)


def replicas_for(config, scene):
    """Independent seeds wanted at ``scene``'s representative point (an int for every scene, or per scene)."""
    rep = config["error_vs_time"]["replicas"]
    return int(rep.get(scene, 1) if isinstance(rep, dict) else rep)


def conduction_g(config, nu):
    """The g token of a conduction point: the configured value or ``rule``."""
    return config["conduction"]["g"].get(nu, G_RULE)


def runs(config, scene):
    """Wildcard dicts of every run of ``scene`` in sweep order."""
    out = []
    if scene == "helfand" and not config.get("helfand"):
        return out  # the equilibrium kappa is optional: a config without it makes no such runs
    if scene in ("eos", "cooling", "conduction", "helfand"):
        c = config[scene]
        for nu in c["nu"]:
            for seed in seeds_for(config, scene, nu):
                wc = {"nu": nu, "N": str(c["N"]), "seed": str(seed)}
                if scene == "conduction":
                    wc["g"] = conduction_g(config, nu)
                out.append(wc)
    elif scene == "leidenfrost":
        for case, cc in config["leidenfrost"]["cases"].items():
            for tc in cc["tc"]:
                for seed in seeds_for(config, scene, case):
                    out.append({"case": case, "N": str(cc["N"]), "tc": tc, "seed": str(seed)})
    elif scene == "leidenfrost_sweep":
        for name in LEIDENFROST_SWEEPS:
            sw = leidenfrost_sweep(config, name)
            if sw is None:
                continue
            for value in sw["values"]:
                for seed in sweep_point_seeds(config, name, value):
                    out.append({"sweep": name, "value": value, "N": str(sw["N"]), "seed": str(seed)})
    else:
        raise ValueError(f"unknown scene {scene!r}")
    return out


def run_records(config, scene, **select):
    """``Run`` records of ``scene`` in sweep order, optionally selected by wildcard values."""
    return [Run(PATTERNS[scene].format(**wc), scene, wc) for wc in runs(config, scene)
            if all(wc.get(k) == str(v) for k, v in select.items())]


def run_paths(config, scene, **select):
    """Run files of ``scene`` (relative to the results root), optionally selected by wildcard values."""
    return [run.path for run in run_records(config, scene, **select)]


def hydro_paths(config, **select):
    """Hydrodynamic solutions of the Leidenfrost runs (relative to the results root), in run order."""
    return [run.hydro for run in run_records(config, "leidenfrost", **select)]


def cli_options(config, scene, wc, r=None):
    """Options of ``scripts/simulate.py SCENE`` for the run with wildcards ``wc`` (docs/run-outputs.md);
    ``r`` replaces the scene's restitution coefficient (cooling, conduction: the restitution study)."""
    md = config["md"]
    section = scene_section(config, scene, wc)
    # a scene's own samples and blocks (optional keys) override the common ones of md
    samples = section.get("samples", md["samples"])
    blocks = section.get("blocks", md["blocks"])
    common = ["--N", wc["N"], "--seed", wc["seed"], "--blocks", blocks,
              "--samples", samples, "--checkpoint-every", md["checkpoint_every"]]
    if scene in ("eos", "eos_walls"):
        c = config["eos"]
        boundary = "walls" if scene == "eos_walls" else c["boundary"]
        opts = ["--nu", wc["nu"], "--aspect", c["aspect"], "--boundary", boundary]
        if boundary == "periodic":  # the walls' box starts from the crystal (its bulk density needs the layers)
            opts += ["--start", c["start"]]
    elif scene == "cooling":
        c = config["cooling"]
        opts = ["--nu", wc["nu"], "--r", r or c["r"], "--T0", c["T0"]]
    elif scene == "conduction":
        c = config["conduction"]
        opts = ["--nu", wc["nu"], "--r", r or c["r"], "--T-hot", c["T_hot"],
                "--T-cold", c["T_cold"], "--aspect", c["aspect"], *_bin_options(c)]
        if wc["g"] != G_RULE:
            opts += ["--g", wc["g"]]
    elif scene == "helfand":
        c = config["helfand"]
        opts = ["--nu", wc["nu"], "--aspect", c["aspect"], "--lag-min", c["lag_min"],
                "--lag-max", c["lag_max"]]
    elif scene == "leidenfrost":
        c = config["leidenfrost"]
        opts = _leidenfrost_options(c, c["cases"][wc["case"]], wc["tc"])
    elif scene == "leidenfrost_sweep":
        c = leidenfrost_sweep(config, wc["sweep"])
        case = dict(c, **{wc["sweep"]: wc["value"]})
        opts = _leidenfrost_options(config["leidenfrost"], case, "0")
    else:
        raise ValueError(f"unknown scene {scene!r}")
    eq, coll, target = lengths_of(config, scene, c, wc)
    if target is None:
        opts += ["--collisions", coll]
    else:
        opts += ["--target-error", target["target_error"], "--max-collisions", target["max_collisions"]]
        if target.get("min_collisions") is not None:
            opts += ["--min-collisions", target["min_collisions"]]
    opts += ["--equilibrate", eq]
    if c.get("equilibration", "fixed") != "fixed":
        opts += ["--equilibration", c["equilibration"]]
    return " ".join(str(o) for o in common + opts)


def _leidenfrost_options(c, case, tc):
    """A Leidenfrost run from its hydrodynamic parameters: the box follows from (R, f, r, N) and the
    run finds its wall temperature (feedback on F) unless the case gives ``T_wall``."""
    opts = ["--R", case["R"], "--F", case["F"], "--f", case["f"], "--r", case["r"], "--tc", tc,
            *_bin_options(c)]
    if case.get("g") is not None:
        opts += ["--g", case["g"]]
    if case.get("T_wall") is not None:
        opts += ["--T-wall", case["T_wall"]]
    else:
        opts += ["--F-tol", c["F_tol"]]
    if c.get("probe_samples") is not None:
        opts += ["--probe-samples", c["probe_samples"]]
    return opts


def leidenfrost_sweep(config, name):
    """The sweep ``name`` (F or R) of ``leidenfrost.sweeps`` with what it does not set taken from the
    Leidenfrost section (equilibrate, samples, bins), or None when it is absent or has no values."""
    sw = ((config["leidenfrost"].get("sweeps") or {}).get(name))
    if not sw or not sw.get("values"):
        return None
    lf = config["leidenfrost"]
    out = {k: lf[k] for k in ("equilibrate", "equilibration", "samples", "bins", "bin_width") if lf.get(k) is not None}
    out.update(sw)
    return out


def scene_section(config, scene, wc):
    """The config section holding a run's lengths and samples (a sweep's own for sweep runs)."""
    if scene == "leidenfrost_sweep":
        return leidenfrost_sweep(config, wc["sweep"])
    return config[SECTION.get(scene, scene)]


def run_lengths(c, N, nu=None):
    """(equilibrate, collisions) per particle of a run with ``N`` disks at area fraction ``nu`` (the
    sweep's string) in scene section ``c``: ``lengths_by_N[N]`` when given (a bigger box relaxes more
    slowly), else ``by_nu[nu]`` (eos: a point that relaxes slowly, the melting region), else
    the section's own."""
    own = (c["equilibrate"], c.get("collisions"))
    by_nu = (c.get("by_nu") or {}).get(nu) if nu is not None else None
    if by_nu is not None:
        own = (by_nu.get("equilibrate", own[0]), by_nu.get("collisions", own[1]))
    by_n = (c.get("lengths_by_N") or {}).get(str(N))
    if by_n is None:
        return own
    return by_n.get("equilibrate", own[0]), by_n["collisions"]


#: the keys of a scene section that ask for a precision instead of a length (docs/precision.md)
TARGET_KEYS = ("target_error", "min_collisions", "max_collisions")


def run_target(c, N, nu=None):
    """The precision a run is measured to, {target_error, max_collisions, min_collisions}, or None for a
    fixed length: the section's ``target_error`` unless the point has a length of its own (``by_nu`` or
    ``lengths_by_N`` with ``collisions``: a point's own setting wins over its section's)."""
    if c.get("target_error") is None:
        return None
    by_nu = (c.get("by_nu") or {}).get(nu) if nu is not None else None
    by_n = (c.get("lengths_by_N") or {}).get(str(N))
    if (by_nu and "collisions" in by_nu) or (by_n and "collisions" in by_n):
        return None
    return {k: c.get(k) for k in TARGET_KEYS}


def lengths_of(config, scene, c, wc):
    """(equilibrate, collisions or None, target or None) of a run of kind ``scene`` in section ``c``. The
    walls' cross-check of the eos (no target estimator) keeps a fixed length, ``validation.eos_walls``'s
    where the eos section is measured to a precision."""
    eq, coll = run_lengths(c, wc["N"], wc.get("nu"))
    if scene == "eos_walls":
        if coll is None:
            coll = (config.get("validation") or {}).get("eos_walls", {}).get("collisions", 1000)
        return eq, coll, None
    return eq, coll, run_target(c, wc["N"], wc.get("nu"))


def expected_collisions(config, scene, c, N, target):
    """Measured collisions per particle a target run is expected to need: from the scene's cost law in
    ``budget.precision_laws`` (rel_err = A (N x collisions per particle)^-alpha, fitted by
    scripts/error_vs_time.py at the representative point), within [min_collisions, max_collisions];
    the maximum without a law."""
    from ..estimators.precision import length_for

    cap = float(target["max_collisions"])
    law = ((config["budget"].get("precision_laws") or {}).get(SCENE_OF.get(scene, scene)))
    if not law:
        return cap
    total = (float(law["A"]) / float(target["target_error"])) ** (1.0 / float(law["alpha"]))
    floor = float(target.get("min_collisions") or 0.02 * cap)
    return min(cap, max(floor, total / float(N)))


def _bin_options(c):
    """Profile bins: a count (``bins``) or a width in diameters (``bin_width``); else the engine's default."""
    if c.get("bins") is not None:
        return ["--bins", c["bins"]]
    if c.get("bin_width") is not None:
        return ["--bin-width", c["bin_width"]]
    return []


#: runs of the restitution study and of the cooling scene's equilibrium reference (r -> 1)
RESTITUTION_PATTERN = "runs/restitution/{scene}_nu{nu}_r{r}_N{N}_s{seed}.nc"


def validation_runs(config):
    """Extra runs of the validation report, {study: [relative paths]}.

    Finite-size and TC runs are ordinary sweep runs at other N or t_c (the scene rules make them);
    restitution runs and the equilibrium reference of the cooling homogeneity check
    (cooling at ``equilibrium_r``, effectively elastic) follow ``RESTITUTION_PATTERN``.
    """
    return {study: [run.path for run in runs] for study, runs in validation_records(config).items()}


def validation_collisions(config):
    """Total collisions of the validation report's extra runs (finite size, TC, restitution, equilibrium)."""
    return sum(collisions(config, run.kind, {"N": run.wildcards["N"]})
               for runs in validation_records(config).values() for run in runs)


def validation_cpu_seconds(config, measured=None):
    """Estimated CPU seconds of the validation report's extra runs, each at its kind's rate
    (``scene_rate``; ``measured`` rates override the config's)."""
    return sum(collisions(config, run.kind, {"N": run.wildcards["N"]}) / scene_rate(config, run.kind, measured)
               for runs in validation_records(config).values() for run in runs)


def validation_records(config):
    """{study: [Run]} of the validation report's extra runs (a restitution run's ``r`` replaces
    the scene's restitution coefficient, as in ``cli_options``)."""
    v = config.get("validation") or {}
    out = {"finite_size_eos": [], "finite_size_conduction": [], "finite_size_leidenfrost": [], "tc": [],
           "restitution": [], "equilibrium": [], "eos_walls": [], "finite_size_helfand": []}
    for scene in REPLICA_SCENES:
        out[f"replicas_{scene}"] = [Run(path, scene, wc) for path, _, wc in replica_runs(config, scene)]

    def add(study, kind, wc, r=None, pattern=None):
        out[study].append(Run((pattern or PATTERNS[kind]).format(**wc, **({"r": r} if r else {})), kind, wc, r))

    ew = v.get("eos_walls")
    if ew:
        N, seed = config["eos"]["N"], config["eos"]["seeds"][0]
        for nu in ew["nu"]:
            add("eos_walls", "eos_walls", {"nu": nu, "N": str(N), "seed": str(seed)})
    fs = v.get("finite_size") or {}
    if fs.get("helfand") and config.get("helfand"):
        # every seed: the equilibrium kappa's error comes from the scatter of independent replicas
        for nu in fs["helfand"]["nu"]:
            for N in fs["helfand"]["N"]:
                for seed in config["helfand"]["seeds"]:
                    add("finite_size_helfand", "helfand", {"nu": nu, "N": str(N), "seed": str(seed)})
    for scene in ("eos", "conduction"):
        spec = fs.get(scene)
        if not spec:
            continue
        seed = str(config[scene]["seeds"][0])
        for nu in spec["nu"]:
            for N in spec["N"]:
                add(f"finite_size_{scene}", scene, {"nu": nu, "N": str(N), "seed": seed, "g": conduction_g(config, nu)})
    for case, sizes in (fs.get("leidenfrost") or {}).items():
        cc = config["leidenfrost"]["cases"][case]
        for N in sizes:
            add("finite_size_leidenfrost", "leidenfrost",
                {"case": case, "N": str(N), "tc": cc["tc"][0], "seed": str(cc["seeds"][0])})
    tc = v.get("tc")
    if tc:
        cc = config["leidenfrost"]["cases"][tc["case"]]
        for t in tc["tc"]:
            for seed in cc["seeds"]:
                add("tc", "leidenfrost", {"case": tc["case"], "N": str(cc["N"]), "tc": t, "seed": str(seed)})
    rs = v.get("restitution")
    if rs:
        for scene in ("cooling", "conduction"):
            wc = {"scene": scene, "nu": rs[scene], "N": str(config[scene]["N"]),
                  "seed": str(config[scene]["seeds"][0]), "g": G_RULE}
            for r in rs["r"]:
                add("restitution", scene, wc, r, RESTITUTION_PATTERN)
    eq_r = v.get("equilibrium_r")
    if eq_r:
        c = config["cooling"]
        for nu in c["nu"]:
            wc = {"scene": "cooling", "nu": nu, "N": str(c["N"]), "seed": str(c["seeds"][0])}
            add("equilibrium", "cooling", wc, eq_r, RESTITUTION_PATTERN)
    return out


def validation_inputs(config):
    """The validation report's inputs, {name: [Run]}: each check's runs, in the order the report
    reads them (scripts/validation_report.py takes one option per name). ``leidenfrost`` holds the
    sweep's runs, then the finite-size and TC runs; each has a hydrodynamic solution (``Run.hydro``)."""
    extra = validation_records(config)
    out = {
        "eos": run_records(config, "eos"),
        "eos_finite_size": extra["finite_size_eos"],
        "eos_walls": extra["eos_walls"],
        "cooling": run_records(config, "cooling"),
        "cooling_equilibrium": extra["equilibrium"],
        "conduction": run_records(config, "conduction"),
        "conduction_finite_size": extra["finite_size_conduction"],
        "conduction_restitution": [run for run in extra["restitution"] if run.kind == "conduction"],
        "cooling_restitution": [run for run in extra["restitution"] if run.kind == "cooling"],
        "helfand": run_records(config, "helfand") + extra["finite_size_helfand"],
        "leidenfrost": run_records(config, "leidenfrost") + extra["finite_size_leidenfrost"] + extra["tc"],
    }
    for scene in REPLICA_SCENES:
        out[f"replicas_{scene}"] = extra[f"replicas_{scene}"]
    return out


REPLICA_SCENES = ("eos", "eos_walls", "cooling", "conduction", "leidenfrost")


def replica_spec(config, scene):
    """(point, n) of the replica check of ``scene`` (``validation.replicas``), or None."""
    spec = ((config.get("validation") or {}).get("replicas") or {}).get(scene)
    if not spec:
        return None
    return str(spec["case"] if scene == "leidenfrost" else spec["point"]), int(spec["n"])


def replica_runs(config, scene):
    """[(relative path, N)] of the ``n`` independent replicas of ``scene``'s replica point: the
    point's own seeds first, then the next unused integers (ordinary run files: a replica that the
    sweep already makes is reused)."""
    spec = replica_spec(config, scene)
    if spec is None:
        return []
    point, n = spec
    if scene == "leidenfrost":
        cc = config["leidenfrost"]["cases"][point]
        seeds = list(seeds_for(config, scene, point))
        N = cc["N"]
        fmt = lambda s: PATTERNS[scene].format(case=point, N=N, tc=cc["tc"][0], seed=s)  # noqa: E731
    elif scene == "eos_walls":  # the walls' runs at the point: validation.eos_walls uses the first seed
        seeds = [config["eos"]["seeds"][0]]
        N = config["eos"]["N"]
        fmt = lambda s: PATTERNS[scene].format(nu=point, N=N, seed=s)  # noqa: E731
    else:
        seeds = list(seeds_for(config, scene, point)) if point in config[scene]["nu"] else []
        N = config[scene]["N"]
        fmt = lambda s: PATTERNS[scene].format(nu=point, N=N, seed=s, g=conduction_g(config, point))  # noqa: E731
    nxt = max(seeds, default=0) + 1
    while len(seeds) < n:
        seeds.append(nxt)
        nxt += 1
    return [(fmt(s), N, _replica_wildcards(config, scene, point, N, s)) for s in seeds[:n]]


def _replica_wildcards(config, scene, point, N, seed):
    if scene == "leidenfrost":
        return {"case": point, "N": str(N), "tc": config["leidenfrost"]["cases"][point]["tc"][0], "seed": str(seed)}
    wc = {"nu": point, "N": str(N), "seed": str(seed)}
    if scene == "conduction":
        wc["g"] = conduction_g(config, point)
    return wc


def all_run_options(config):
    """(where, scene, options) of every MD run the workflow can make: the sweeps' points and the
    validation report's extra runs; ``where`` names the config entry the run comes from and
    ``options`` are the run's ``simulate.py`` options (``cli_options``)."""
    for scene in SWEEP_SCENES:
        for wc in runs(config, scene):
            if scene == "leidenfrost":
                where = f"leidenfrost.cases.{wc['case']} (N = {wc['N']}, tc = {wc['tc']!r})"
            elif scene == "leidenfrost_sweep":
                where = f"leidenfrost.sweeps.{wc['sweep']} value {wc['value']!r} (N = {wc['N']})"
            else:
                where = f"{scene}.nu {wc['nu']!r} (N = {wc['N']})"
            yield where, SCENE_OF.get(scene, scene), cli_options(config, scene, wc)
    for study, specs in validation_records(config).items():
        for scene, wc, r in ((run.kind, run.wildcards, run.r) for run in specs):
            what = f"case {wc['case']}" if scene == "leidenfrost" else f"nu {wc['nu']!r}"
            where = f"validation {study.replace('_', ' ')} run ({scene}, {what}, N = {wc['N']}" + \
                (f", r = {r!r})" if r is not None else ")")
            yield where, SCENE_OF.get(scene, scene), cli_options(config, scene, wc, r=r)


def collisions(config, scene, wc, cap=False):
    """Total collisions of a run (equilibration + measurement; a target run's measurement from its
    scene's cost law, ``expected_collisions``; a detected equilibration the measured share of its cap,
    ``equilibration_fraction``, or with ``cap`` the whole cap: a scheduler's request)."""
    c = scene_section(config, scene, wc)
    eq, coll, target = lengths_of(config, scene, c, wc)
    if target is not None:
        coll = expected_collisions(config, scene, c, wc["N"], target)
    if c.get("equilibration", "fixed") == "detect" and not cap:
        eq = float(eq) * equilibration_fraction(config, scene)
    return int(wc["N"]) * (float(eq) + float(coll))


def equilibration_fraction(config, scene):
    """The share of its cap a detected equilibration is expected to use (``budget.detected_equilibration``,
    measured), 1 for a scene without a measurement."""
    measured = config["budget"].get("detected_equilibration") or {}
    return float(measured.get(SCENE_OF.get(scene, scene), 1.0))


def scene_rate(config, scene, measured=None):
    """Collisions per CPU second of a run kind: its rate in ``measured`` (e.g. from finished runs) or
    in the config's ``budget.scene_collisions_per_cpu_second`` (from benchmarks/engine_speed.py or a
    finished run), else its scene's there (a Leidenfrost sweep point is a Leidenfrost run), else the
    common ``collisions_per_cpu_second``."""
    b = config["budget"]
    for rates in (measured or {}, b.get("scene_collisions_per_cpu_second") or {}):
        for kind in (scene, SCENE_OF.get(scene)):
            if kind in rates:
                return float(rates[kind])
    return float(b["collisions_per_cpu_second"])


def job_startup_seconds(config):
    """Measured start-up and output cost of one MD job outside the engine (``budget.job_startup_seconds``)."""
    return float(config["budget"]["job_startup_seconds"])


def runtime_minutes(config, scene, wc):
    """Scheduler runtime request for a run: estimated CPU time times the safety factor, plus 5 min
    for start-up (numba compilation on a cold cache)."""
    b = config["budget"]
    cpu = collisions(config, scene, wc, cap=True) / scene_rate(config, scene)
    return int(math.ceil(cpu * float(b["runtime_safety_factor"]) / 60.0)) + 5


def mem_mb(wc):
    """Memory request of an MD run: the engine's arrays are O(N) and small; the rest is the interpreter."""
    return 1000 + int(wc["N"]) // 10


def overhead_cpu_seconds(config, n_runs, startup=None):
    """The workflow's CPU time outside the engine: ``startup`` (default ``budget.job_startup_seconds``)
    per MD job plus ``budget.postprocessing_cpu_seconds`` for the collect, fit, table and plot jobs."""
    startup = job_startup_seconds(config) if startup is None else float(startup)
    return n_runs * startup + float(config["budget"]["postprocessing_cpu_seconds"])


def budget(config):
    """Per-scene summary: runs, collisions, estimated CPU seconds at the configured speed (per scene if given)."""
    out = {}
    for scene in SWEEP_SCENES:
        rs = runs(config, scene)
        ncoll = sum(collisions(config, scene, wc) for wc in rs)
        rate = scene_rate(config, scene)
        out[scene] = {"runs": len(rs), "collisions": ncoll, "rate": rate, "cpu_seconds": ncoll / rate}
    return out


# ------------------------------------------------------------------ event-chain Monte Carlo (eos.ecmc)
ECMC_PATTERN = "runs/ecmc/nu{nu}_N{N}_s{seed}.nc"
#: the settings of an ECMC point (``eos.ecmc``, each with its default there)
ECMC_SETTINGS = ("sweeps", "equilibrate", "blocks", "seeds")


def ecmc_settings(config, nu):
    """sweeps, equilibrate, blocks and seeds of the ECMC point nu (eos.ecmc, its by_nu entry first)."""
    c = config["eos"]["ecmc"]
    return {**{k: c[k] for k in ECMC_SETTINGS}, **c["by_nu"].get(nu, {})}


def ecmc_runs(config):
    """One dict per ECMC run the config asks for: nu (as written), N (eos.N), seed, its settings and path."""
    c = config["eos"].get("ecmc") or {}
    N = int(config["eos"]["N"])
    out = []
    for nu in c.get("nu", []):
        s = ecmc_settings(config, nu)
        for seed in s["seeds"]:
            out.append(dict(s, nu=nu, N=N, seed=seed, path=ECMC_PATTERN.format(nu=nu, N=N, seed=seed)))
    return out


def ecmc_cpu_seconds(config):
    """Estimated CPU time of the ECMC runs: a chain of length ell lifts about ell (Z - 1) / (pi/4) times
    (the mean projected contact distance is pi/4), with Z from Eqs. 1-2 and ell = sqrt(N)/4."""
    import numpy as np

    from .. import closures
    from ..ecmc import default_ell

    rate = float(config["budget"]["ecmc_lifts_per_cpu_second"])
    lifts = 0.0
    for run in ecmc_runs(config):
        N = run["N"]
        ell = default_ell(N)
        lifts += (run["sweeps"] + run["equilibrate"]) * N * ell * (float(closures.Z(float(run["nu"]))) - 1.0) / (np.pi / 4)
    return lifts / rate
