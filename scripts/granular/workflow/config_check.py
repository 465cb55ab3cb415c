"""Physical checks of the workflow configuration (after the JSON schema).

Before the schema, ``check_keys`` names an unknown key (a misspelt section or
option) in one line with the nearest known key. The schema checks structure and
types; this module checks what a schema cannot say about decimal strings: ranges
(nu < nu_c, 0 < r <= 1, T_hot > T_cold, ...), cross-references (Fig. 3's point is
in the conduction sweep, the representative points exist, ...), and, for every MD
run of every sweep and of the validation report, the checks its scene makes before
simulating (the same code: the run's options are parsed and its scene built), so a
box its disks cannot fill or wall-fit windows that overlap stop ``snakemake -n``
instead of a job. Every message names the config entry.

``config`` carries the schema's defaults (``configs.load``, or the Snakefile after its
schema validation): options with a default are indexed, never given a second default here.
"""
from __future__ import annotations

import difflib
import math
import os
import shlex

from ..closures import NU_C


class ConfigError(ValueError):
    """A configuration value is out of its physical range."""


def _num(value, where):
    # The same few lines as the hydrodynamic solver's parameter check (granular.hydro), on
    # purpose: each raises its own error type naming its own input (a config entry here, a solver
    # parameter there), and neither module should import the other for five lines.
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"config error: {where} = {value!r} is not a number") from None
    if not math.isfinite(x):
        raise ConfigError(f"config error: {where} = {value!r} is not finite")
    return x


def _area_fraction(value, where):
    nu = _num(value, where)
    if not 0.0 < nu < NU_C:
        raise ConfigError(f"config error: {where} = {value!r} must satisfy 0 < nu < nu_c = {NU_C:.6f} "
                          "(close packing of disks)")
    return nu


def _restitution(value, where, elastic_ok=True):
    r = _num(value, where)
    if not (0.0 < r <= 1.0 if elastic_ok else 0.0 < r < 1.0):
        raise ConfigError(f"config error: {where} = {value!r} must satisfy 0 < r {'<=' if elastic_ok else '<'} 1")
    return r


def _positive(value, where):
    x = _num(value, where)
    if x <= 0:
        raise ConfigError(f"config error: {where} = {value!r} must be > 0")
    return x


def check_all(config, schema=None):
    """Every check ``snakemake -n`` makes of a config, in order: unknown keys (one line with the
    nearest known key), the schema (its defaults filled into ``config``), then :func:`check`.
    Raises ConfigError naming the entry; returns the warnings."""
    import jsonschema

    from . import configs

    schema = configs.SCHEMA if schema is None else schema
    check_keys(config, schema)
    try:
        configs.with_defaults(config, schema)
    except jsonschema.ValidationError as e:
        where = ".".join(str(k) for k in e.absolute_path) or "the config's top level"
        raise ConfigError(f"config error: {where}: {e.message}") from None
    return check(config)


def check_lengths(section, name):
    """A scene section measures for a fixed length (``collisions``) or to a precision (``target_error``
    with ``max_collisions``), never both; a minimum no larger than the maximum."""
    has_len, has_target = section.get("collisions") is not None, section.get("target_error") is not None
    if has_len and has_target:
        raise ConfigError(f"config error: {name} has both collisions = {section['collisions']} (a fixed length) and "
                          f"target_error = {section['target_error']} (a precision): give one (docs/precision.md)")
    if not has_len and not has_target:
        raise ConfigError(f"config error: {name} needs collisions (a fixed length) or target_error with "
                          "max_collisions (a precision)")
    if has_target:
        if section.get("max_collisions") is None:
            raise ConfigError(f"config error: {name}.target_error needs {name}.max_collisions (the longest "
                              "measurement, where a run stops if the target is not reached)")
        lo, hi = section.get("min_collisions"), float(section["max_collisions"])
        if lo is not None and float(lo) > hi:
            raise ConfigError(f"config error: {name}.min_collisions = {lo} exceeds {name}.max_collisions = {hi:g}")
    else:
        for key in ("min_collisions", "max_collisions"):
            if section.get(key) is not None:
                raise ConfigError(f"config error: {name}.{key} is for a section with target_error; "
                                  f"{name} has a fixed length (collisions)")


def _check_representative_points(config, pts, lf):
    """The Leidenfrost point is a case or SWEEP=VALUE of a sweep with that value; the helfand and ecmc
    points are points of their sweeps."""
    lp = str(pts["leidenfrost"])
    if "=" in lp:
        name, _, value = (x.strip() for x in lp.partition("="))
        sw = (lf.get("sweeps") or {}).get(name) or {}
        if value not in (sw.get("values") or []):
            raise ConfigError(f"config error: error_vs_time.points.leidenfrost = {lp!r}: {value!r} is not in "
                              f"leidenfrost.sweeps.{name}.values {sw.get('values') or []}")
    elif lp not in lf["cases"]:
        raise ConfigError(f"config error: error_vs_time.points.leidenfrost = {lp!r} is not one of the cases "
                          f"{sorted(lf['cases'])} (or SWEEP=VALUE, a point of a Leidenfrost sweep)")
    if pts.get("helfand") is not None:
        h = config.get("helfand") or {}
        if pts["helfand"] not in (h.get("nu") or []):
            raise ConfigError(f"config error: error_vs_time.points.helfand = {pts['helfand']!r} is not in helfand.nu "
                              f"{h.get('nu') or []}")
    if pts.get("ecmc") is not None:
        mc = config["eos"].get("ecmc") or {}
        if pts["ecmc"] not in (mc.get("nu") or []):
            raise ConfigError(f"config error: error_vs_time.points.ecmc = {pts['ecmc']!r} is not in eos.ecmc.nu "
                              f"{mc.get('nu') or []}")


def check(config):
    """Raise ConfigError for the first out-of-range entry; return the list of warnings."""
    warnings = []
    check_results(config)
    for scene in ("eos", "cooling", "conduction", "helfand"):
        if config.get(scene):
            check_lengths(config[scene], scene)
    for scene in ("eos", "cooling", "conduction"):
        for i, nu in enumerate(config[scene]["nu"]):
            _area_fraction(nu, f"{scene}.nu[{i}]")
        _check_distinct_values(config[scene]["nu"], f"{scene}.nu")
    h = config.get("helfand")
    if h:
        for i, nu in enumerate(h["nu"]):
            _area_fraction(nu, f"helfand.nu[{i}]")
        _check_distinct_values(h["nu"], "helfand.nu")
        _positive(h["aspect"], "helfand.aspect")
        lo, hi = float(h["lag_min"]), float(h["lag_max"])
        if not hi >= 1.5 * lo:
            raise ConfigError(f"config error: helfand.lag_max = {hi:g} must be at least 1.5 x helfand.lag_min = {lo:g}")
        blocks = int(h.get("blocks", config["md"]["blocks"]))  # the scene's own blocks override md's
        key = "collisions" if h.get("target_error") is None else "min_collisions"
        shortest = h.get(key) or 0.02 * float(h.get("max_collisions") or 0)
        if float(shortest) / blocks <= hi:
            raise ConfigError(f"config error: helfand.{key} = {shortest} gives blocks of "
                              f"{float(shortest) / blocks:g} collisions per particle, not longer than "
                              f"helfand.lag_max = {hi:g}")
    _positive(config["eos"]["aspect"], "eos.aspect")
    for nu in config["eos"].get("by_nu") or {}:
        if nu not in config["eos"]["nu"]:
            raise ConfigError(f"config error: eos.by_nu has an entry for nu = {nu!r}, which is not in "
                              f"eos.nu {config['eos']['nu']} (write the key exactly as in the list)")
    mc = config["eos"].get("ecmc")
    if mc:
        for i, nu in enumerate(mc["nu"]):
            _area_fraction(nu, f"eos.ecmc.nu[{i}]")
        _check_distinct_values(mc["nu"], "eos.ecmc.nu")
        for nu in mc.get("by_nu") or {}:
            if nu not in mc["nu"]:
                raise ConfigError(f"config error: eos.ecmc.by_nu has an entry for nu = {nu!r}, which is not in "
                                  f"eos.ecmc.nu {mc['nu']} (write the key exactly as in the list)")
        missing = [nu for nu in mc["nu"] if nu not in config["eos"]["nu"]]
        if missing or config["eos"].get("boundary", "periodic") != "periodic":
            warnings.append(f"eos.ecmc: {', '.join(missing) or 'every point'} has no periodic EDMD run in the same "
                            "box (eos.nu, eos.boundary), so tables/eos_ecmc.csv compares it with the references only")
    _restitution(config["cooling"]["r"], "cooling.r", elastic_ok=False)
    _positive(config["cooling"]["T0"], "cooling.T0")

    c = config["conduction"]
    _restitution(c["r"], "conduction.r")
    t_hot = _positive(c["T_hot"], "conduction.T_hot")
    t_cold = _positive(c["T_cold"], "conduction.T_cold")
    if t_hot <= t_cold:
        raise ConfigError(f"config error: conduction.T_hot = {t_hot} must exceed conduction.T_cold = {t_cold} "
                          "(the hot wall is at the bottom)")
    _positive(c["aspect"], "conduction.aspect")
    for nu, g in c["g"].items():
        if nu not in c["nu"]:
            raise ConfigError(f"config error: conduction.g has an entry for nu = {nu!r}, which is not in "
                              f"conduction.nu {c['nu']} (write the key exactly as in the list)")
        _positive(g, f"conduction.g[{nu!r}]")
    if c["fig3_nu"] not in c["nu"]:
        raise ConfigError(f"config error: conduction.fig3_nu = {c['fig3_nu']!r} is not in conduction.nu {c['nu']}")

    lf = config["leidenfrost"]
    for name, case in lf["cases"].items():
        where = f"leidenfrost.cases.{name}"
        for key in ("R", "F", "g", "T_wall"):
            if key in case:  # g and T_wall are optional (g = F / H; T_wall found by feedback)
                _positive(case[key], f"{where}.{key}")
        f = _num(case["f"], f"{where}.f")
        if not 0.0 < f < 1.0:
            raise ConfigError(f"config error: {where}.f = {case['f']!r} must satisfy 0 < f = nu_mean/nu_c < 1")
        _restitution(case["r"], f"{where}.r", elastic_ok=False)
        for i, tc in enumerate(case["tc"]):
            if _num(tc, f"{where}.tc[{i}]") < 0:
                raise ConfigError(f"config error: {where}.tc[{i}] = {tc!r} must be >= 0 (0 = TC model off)")
        _check_distinct_values(case["tc"], f"{where}.tc")
    _check_leidenfrost_sweeps(lf.get("sweeps") or {})
    if lf["snapshot_case"] not in lf["cases"]:
        raise ConfigError(f"config error: leidenfrost.snapshot_case = {lf['snapshot_case']!r} is not one of the "
                          f"cases {sorted(lf['cases'])}")

    pts = config["error_vs_time"]["points"]
    for scene in ("eos", "cooling", "conduction"):
        if pts[scene] not in config[scene]["nu"]:
            raise ConfigError(f"config error: error_vs_time.points.{scene} = {pts[scene]!r} is not in "
                              f"{scene}.nu {config[scene]['nu']}")
    _check_representative_points(config, pts, lf)
    fr = config["error_vs_time"]["fractions"]
    if max(fr) != 1.0:
        warnings.append("error_vs_time.fractions does not include 1.0: the full-length error is not shown")
    _check_validation(config)
    warnings += _check_runs(config)
    for scene in ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "error_vs_time"):
        opts = (config.get("plots") or {}).get(scene) or {}
        for key in ("xlim", "ylim"):
            lim = opts.get(key)
            if lim is not None and not lim[0] < lim[1]:
                raise ConfigError(f"config error: plots.{scene}.{key} = {lim} must be increasing")
    return warnings


def check_results(config):
    """``results`` must name a folder that exists or can be made and takes files (not a regular
    file, not under one, not read-only): one line naming it, before Snakemake plans a job."""
    from ..io import OutputPathError, check_output_folder

    path = config["results"]
    if not isinstance(path, str) or not path.strip():
        raise ConfigError(f"config error: results = {path!r}: need the folder every output goes under")
    if os.path.exists(path) and not os.path.isdir(path):
        raise ConfigError(f"config error: results = {path!r} is a regular file, not a folder (every output goes "
                          "under it)")
    try:
        check_output_folder(path, f"results = {path!r}")
    except OutputPathError as e:
        raise ConfigError(f"config error: {e}") from None


def sweep_section(scene):
    """The config section of a run kind (the eos runs with walls share the eos section)."""
    return "eos" if scene == "eos_walls" else scene


def _check_leidenfrost_sweeps(sweeps):
    """Each sweep's fixed parameters and values in range (values: the swept F or R)."""
    for name, sw in sweeps.items():
        where = f"leidenfrost.sweeps.{name}"
        fixed = "R" if name == "F" else "F"
        _positive(sw[fixed], f"{where}.{fixed}")
        f = _num(sw["f"], f"{where}.f")
        if not 0.0 < f < 1.0:
            raise ConfigError(f"config error: {where}.f = {sw['f']!r} must satisfy 0 < f = nu_mean/nu_c < 1")
        _restitution(sw["r"], f"{where}.r", elastic_ok=False)
        if "g" in sw:
            _positive(sw["g"], f"{where}.g")
        for i, v in enumerate(sw["values"]):
            _positive(v, f"{where}.values[{i}]")
        _check_distinct_values(sw["values"], f"{where}.values")


def _check_validation(config):
    """The validation report compares its extra runs with sweep points: those must exist."""
    v = config.get("validation") or {}
    for scene, spec in (v.get("finite_size") or {}).items():
        if scene == "leidenfrost":
            for case in spec:
                if case not in config["leidenfrost"]["cases"]:
                    raise ConfigError(f"config error: validation.finite_size.leidenfrost has {case!r}, which "
                                      f"is not one of the cases {sorted(config['leidenfrost']['cases'])}")
            continue
        if scene == "helfand" and not config.get("helfand"):
            raise ConfigError("config error: validation.finite_size.helfand needs a helfand section")
        for nu in spec["nu"]:
            if nu not in config[scene]["nu"]:
                raise ConfigError(f"config error: validation.finite_size.{scene}.nu has {nu!r}, which is not in "
                                  f"{scene}.nu {config[scene]['nu']} (the default size comes from the sweep)")
    for scene, spec in (v.get("replicas") or {}).items():
        if scene == "leidenfrost":
            if spec["case"] not in config["leidenfrost"]["cases"]:
                raise ConfigError(f"config error: validation.replicas.leidenfrost.case = {spec['case']!r} is not one "
                                  f"of the cases {sorted(config['leidenfrost']['cases'])}")
        elif spec["point"] not in config[sweep_section(scene)]["nu"]:
            raise ConfigError(f"config error: validation.replicas.{scene}.point = {spec['point']!r} is not in "
                              f"{sweep_section(scene)}.nu {config[sweep_section(scene)]['nu']}")
    for nu in (v.get("eos_walls") or {}).get("nu", []):
        if nu not in config["eos"]["nu"]:
            raise ConfigError(f"config error: validation.eos_walls.nu has {nu!r}, which is not in eos.nu "
                              f"{config['eos']['nu']} (the virial run at that point is the reference)")
    rs = v.get("restitution")
    if rs:
        for i, r in enumerate(rs["r"]):
            _restitution(r, f"validation.restitution.r[{i}]", elastic_ok=False)
        for scene in ("cooling", "conduction"):
            if rs[scene] not in config[scene]["nu"]:
                raise ConfigError(f"config error: validation.restitution.{scene} = {rs[scene]!r} is not in "
                                  f"{scene}.nu {config[scene]['nu']}")
    if v.get("equilibrium_r"):
        _restitution(v["equilibrium_r"], "validation.equilibrium_r", elastic_ok=False)
    tc = v.get("tc")
    if tc:
        if tc["case"] not in config["leidenfrost"]["cases"]:
            raise ConfigError(f"config error: validation.tc.case = {tc['case']!r} is not one of the cases "
                              f"{sorted(config['leidenfrost']['cases'])}")
        for i, t in enumerate(tc["tc"]):
            if _num(t, f"validation.tc.tc[{i}]") < 0:
                raise ConfigError(f"config error: validation.tc.tc[{i}] = {t!r} must be >= 0")


def _check_distinct_values(values, where):
    """Two strings naming the same number ("0.87" and "0.870") would run one point twice."""
    seen = {}
    for v in values:
        x = float(v)
        if x in seen:
            raise ConfigError(f"config error: {where} lists {seen[x]!r} and {v!r}, the same value twice")
        seen[x] = v


def _check_runs(config):
    """Every MD run's scene, built from the run's own options as its job would (nothing simulated);
    returns the scenes' warnings (options one of which wins by design), each once, naming the run.
    Free memory is not compared: the runs may be meant for other machines (a cluster)."""
    from ..scenes import ParameterError
    from ..scenes.cli import scene_from_argv
    from . import sweep

    warnings = []
    for where, scene, opts in sweep.all_run_options(config):
        try:
            built = scene_from_argv([scene, *shlex.split(opts), "--out", "run.nc"], check_memory_here=False)
        except ParameterError as e:
            raise ConfigError(f"config error: {where}: {e}") from None
        warnings += [f"{where}: {w}" for w in built.warnings if f"{where}: {w}" not in warnings]
    return warnings


def _resolve(schema, root):
    while isinstance(schema, dict) and "$ref" in schema:
        ref = schema["$ref"]
        if not ref.startswith("#/"):
            return {}
        node = root
        for part in ref[2:].split("/"):
            node = node.get(part, {})
        schema = node
    return schema if isinstance(schema, dict) else {}


def unknown_key(config, schema, root=None, path=""):
    """The first key of ``config`` the schema does not know, as (dotted path, known keys), or None.
    Follows ``properties``, ``$ref`` and mapping objects (``additionalProperties`` as a schema)."""
    root = schema if root is None else root
    schema = _resolve(schema, root)
    if not isinstance(config, dict) or schema.get("type") not in (None, "object"):
        return None
    props = schema.get("properties", {})
    extra = schema.get("additionalProperties", True)
    for key, value in config.items():
        where = f"{path}.{key}" if path else str(key)
        if key in props:
            sub = props[key]
        elif extra is False:
            return where, sorted(props)
        elif isinstance(extra, dict):
            sub = extra
        else:
            continue
        found = unknown_key(value, sub, root, where)
        if found:
            return found
    return None


def check_keys(config, schema):
    """ConfigError in one line for an unknown key (before the schema's long report), suggesting the
    nearest known key. ``schema``: the JSON schema as a dict or the path of its YAML file."""
    if not isinstance(schema, dict):
        import yaml

        with open(schema) as fh:
            schema = yaml.safe_load(fh)
    found = unknown_key(config, schema)
    if found is None:
        return
    where, known = found
    key = where.rsplit(".", 1)[-1]
    close = difflib.get_close_matches(str(key), known, n=1, cutoff=0.5)
    section = "section" if "." not in where else "key"
    hint = f"did you mean {close[0]!r}? " if close else ""
    raise ConfigError(f"config error: unknown {section} {where!r}; {hint}known: {', '.join(known)}")
