"""Drive a scene: equilibrate, sample, checkpoint, resume, write one netCDF file.

The run is a fixed plan of steps (equilibration chunks by collision count, then
measurement samples at fixed time spacing); a checkpoint holds the whole engine
state, the measurement arrays and the step index, so a killed run restarted
with the same command continues exactly where the checkpoint left it and ends
with the same bits as an uninterrupted run. Outputs and checkpoints are written
to a temporary name and renamed, so a file that exists is complete.
"""
import datetime as _dt
import hashlib
import json
import os
import sys
import time
import zipfile

import numpy as np

from .. import __version__
from ..engine import HardDiskSystem
from ..engine.system import check_state_dict
from ..io import write_netcdf_atomic, write_npz_atomic
from .base import measurement_samples_max

EQUILIBRATION_CHUNKS = 10
#: detected equilibration: chunks of the cap, and the fewest before the test may end it (the
#: test looks at the last half of the chunks, so at least DETECT_MIN_CHUNKS / 2 of them)
DETECT_CHUNKS = 40
DETECT_MIN_CHUNKS = 8
#: the stationarity test: |drift over the last half of the chunks| within this many standard errors
DETECT_Z = 3.0
#: when no equilibration is asked for, this many collisions per particle still
#: measure the collision rate that sets the sampling interval
PILOT_COLLISIONS = 2.0


class Plan:
    """What a run does next, decided from its parameters and its progress (``extra``, checkpointed).

    Equilibration chunks, then measurement samples; see ``run_scene``. Fixed lengths reproduce the
    plan of ``EQUILIBRATION_CHUNKS`` chunks and ``blocks x samples`` samples exactly.
    """

    def __init__(self, scene):
        p = scene.p
        self.p = p
        self.detect = p.get("equilibration", "fixed") == "detect"
        self.chunks = DETECT_CHUNKS if self.detect else EQUILIBRATION_CHUNKS
        self.per_chunk = max(p["equilibrate"], PILOT_COLLISIONS) * p["N"] / self.chunks
        self.target = p.get("target_error")
        self.n_min = p["blocks"] * p["samples"]
        self.n_max = measurement_samples_max(p)

    # -- equilibration ---------------------------------------------------------------------------
    def equilibration_step(self, scene, system, extra):
        chunk = extra["eq_chunks"]
        scene.equilibrate_chunk(system, chunk, int(round(self.per_chunk)))
        extra["eq_chunks"] = chunk + 1
        if self.detect:
            probe = scene.stationarity_probe(system)
            if extra["eq_probe"] is not None and probe is not None:
                for name, value in scene.stationarity_values(extra["eq_probe"], probe).items():
                    extra["eq_values"].setdefault(name, []).append(float(value))
            extra["eq_probe"] = probe
            if extra["eq_chunks"] >= DETECT_MIN_CHUNKS and self._stationary(scene, extra):
                extra["eq_done"] = True
        if extra["eq_chunks"] >= self.chunks:
            extra["eq_done"] = True

    def _stationary(self, scene, extra):
        """Every value series drift-free over the last half of the chunks, and the scene's own condition."""
        from ..estimators.precision import stationary_since

        tests = {}
        for name, values in extra["eq_values"].items():
            ok, res = stationary_since(values, DETECT_MIN_CHUNKS // 2, DETECT_Z)
            if res is None or not ok:
                return False
            tests[name] = round(res["t"], 3)
        ready = scene.stationarity_ready(extra["eq_values"])
        if ready:
            extra["eq_test"] = tests
        return ready

    def start_measurement(self, scene, system, extra):
        # the sampling interval follows from the collision rate seen in equilibration
        rate = system.pair_collisions / system.time if system.time > 0 else np.nan
        if not np.isfinite(rate) or rate <= 0:
            raise RuntimeError("no collisions during equilibration: cannot set the sampling interval")
        p = self.p
        extra["dt_sample"] = p["collisions"] * system.N / (rate * self.n_min)
        extra["t_equil_end"] = system.time
        extra["coll_equil_end"] = system.pair_collisions
        extra["events_equil_end"] = system.events
        extra["next_check"] = self.n_min
        system.set_restitution(p["r"])
        return scene.start_measurement(system, self.n_max)

    # -- measurement ----------------------------------------------------------------------------
    def measurement_step(self, scene, system, m, extra):
        k = extra["n_samples"] + 1
        system.advance_by(extra["dt_sample"])
        scene.sample(system, m, k)
        extra["n_samples"] = k
        if self.target is None:
            if k >= self.n_min:
                extra["stop"] = "fixed length"
            return
        if k >= extra["next_check"]:
            from ..estimators.blocks import split_blocks
            from ..estimators.precision import reached

            value, err = scene.headline(m, k, split_blocks(k, self.p["blocks"]))
            rel = abs(err / value) if value else np.inf
            extra["rel_err"] = float(rel)
            extra["checks"] += 1
            # the length the target needs if err ~ n^-1/2, smoothed over the checks (the error of an
            # error is noisy, and a jumping ETA tells the user nothing)
            need = min(self.n_max, max(k, k * (rel / self.target) ** 2)) if np.isfinite(rel) else self.n_max
            prev = extra.get("n_plan") or need
            extra["n_plan"] = float(np.sqrt(prev * need))
            # at least two checks per block: the run stops within one block of the target
            extra["next_check"] = k + max(1, k // (2 * self.p["blocks"]))
            if reached(rel, self.target):
                extra["stop"] = "target error reached"
                return
        if k >= self.n_max:
            extra["stop"] = "maximum length reached"

    def truncate(self, m, n):
        """The measurement arrays cut to the n samples taken (rows 0..n of per-sample arrays)."""
        if n >= self.n_max:
            return m
        return {k: (v[:n + 1] if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == self.n_max + 1 else v)
                for k, v in m.items()}

    # -- bookkeeping ------------------------------------------------------------------------------
    def step(self, extra):
        return extra["eq_chunks"] + extra["n_samples"]

    def collisions_done(self, extra):
        """Collisions of the steps already done (0 on a fresh start; on resume, estimated)."""
        done = extra["eq_chunks"] * self.per_chunk
        return done + extra["n_samples"] / self.n_min * self.p["collisions"] * self.p["N"]

    def fraction_done(self, collisions, extra):
        """Equilibration by collisions; the measurement by samples, since it runs for a fixed time whose
        collision count follows the state (a Leidenfrost cluster densifies and collides more). With a
        target the measurement's length is predicted from the last error (err ~ n^-1/2)."""
        p = self.p
        eq = self.chunks * self.per_chunk
        n_plan = self.n_min
        if self.target is not None and extra.get("n_plan"):
            n_plan = min(self.n_max, max(self.n_min, extra["n_samples"], extra["n_plan"]))
        planned = eq + n_plan / self.n_min * p["collisions"] * p["N"]
        if not extra["eq_done"]:
            return collisions / planned if planned > 0 else 0.0
        eq_done = extra["eq_chunks"] * self.per_chunk
        meas = extra["n_samples"] / n_plan * (planned - eq)
        return (eq_done + meas) / (eq_done + planned - eq) if planned > 0 else 0.0

    def attrs(self, extra, N):
        """The run's equilibration and stopping record for the output's attributes."""
        out = dict(equilibration=self.p.get("equilibration", "fixed"),
                   equilibration_chunks=extra["eq_chunks"],
                   equilibration_collisions_per_particle=extra["eq_chunks"] * self.per_chunk / N)
        if self.detect:
            out.update(equilibration_detected=int(extra["eq_test"] is not None),
                       equilibration_test=json.dumps(extra["eq_test"] or {}),
                       equilibration_cap_collisions_per_particle=self.chunks * self.per_chunk / N)
        out["stop_reason"] = extra["stop"]
        if self.target is not None:
            out.update(target_error=float(self.target), target_checks=extra["checks"],
                       target_rel_err_at_stop=float(extra["rel_err"]) if extra["rel_err"] is not None else np.nan,
                       min_collisions=float(self.p["min_collisions"]), max_collisions=float(self.p["max_collisions"]))
        return out


class Progress:
    """Progress lines on stderr: fraction done, collision rate, simulated time, ETA."""

    def __init__(self, label, every=10.0, stream=None, enabled=True, collisions_start=0):
        self.label = label
        self.every = every
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.t_start = time.monotonic()
        self.t_last = -np.inf
        self.c_start = collisions_start

    def update(self, fraction, collisions, sim_time, phase, force=False):
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self.t_last < self.every:
            return
        self.t_last = now
        elapsed = now - self.t_start
        rate = (collisions - self.c_start) / elapsed if elapsed > 0 else 0.0
        eta = elapsed * (1 - fraction) / fraction if fraction > 0 else float("nan")
        eta_s = format_duration(eta)
        print(f"[{self.label}] {phase:<11s} {100 * fraction:5.1f}% | {rate:.3g} coll/s | "
              f"t = {sim_time:.5g} | collisions {collisions:.4g} | ETA {eta_s}",
              file=self.stream, flush=True)


def format_duration(seconds):
    """'1 day, 2:03:04' for a duration in seconds; '?' when unknown, years beyond ~3 years (a
    timedelta overflows above 1e9 days), never an exception."""
    if not np.isfinite(seconds) or seconds < 0:
        return "?"
    if seconds >= 1e8:
        return f"{seconds / 3.156e7:.3g} years"
    return str(_dt.timedelta(seconds=int(seconds)))


def save_checkpoint_or_warn(path, scene, system, m, step, extra):
    """``save_checkpoint``; a failed write (disk full, permission lost) is one warning line and the
    run goes on: the last good checkpoint stays under its name (the write is atomic). Returns
    whether the checkpoint was written."""
    from ..io import OutputWriteError

    try:
        save_checkpoint(path, scene, system, m, step, extra)
    except OutputWriteError as e:
        print(f"[{scene.name}] warning: checkpoint at step {step} not saved: {e}; the run goes on and a "
              "rerun resumes from the last checkpoint saved", file=sys.stderr, flush=True)
        return False
    return True


def parameters_hash(scene):
    blob = json.dumps({"scene": scene.name, "params": scene.p}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def save_checkpoint(path, scene, system, m, step, extra):
    arrays = {"sys__" + k: v for k, v in system.state_dict().items()}
    arrays.update({"m__" + k: v for k, v in m.items()})
    meta = dict(extra, step=step, hash=parameters_hash(scene), geometry=scene.geometry(),
                params=json.loads(json.dumps(scene.p, default=str)))
    arrays["meta"] = np.array(json.dumps(meta))
    write_npz_atomic(path, arrays)


#: meta entries that are not run state carried over on resume
META_KEYS = ("step", "hash", "geometry", "params")


def set_aside(path, tag, scene, why):
    """Move a checkpoint that cannot be used to ``PATH.TAG`` (kept for inspection; never
    overwritten: a counter is appended) and say so on stderr; the run starts afresh."""
    aside = f"{path}.{tag}"
    i = 1
    while os.path.exists(aside):
        aside = f"{path}.{tag}.{i}"
        i += 1
    os.replace(path, aside)
    print(f"[{scene.name}] warning: checkpoint {path} {why}; moved it to {aside} and starting afresh",
          file=sys.stderr, flush=True)


def _changed_parameters(old, new):
    """'nu 0.8 -> 0.85, N 200 -> 400' for the parameters that differ (old: from the checkpoint)."""
    new = json.loads(json.dumps(new, default=str))
    keys = sorted(set(old) | set(new))
    return ", ".join(f"{k} {old.get(k)!r} -> {new.get(k)!r}" for k in keys if old.get(k) != new.get(k))


def load_checkpoint(path, scene):
    """Return (system state dict, measurement dict, meta), or None when there is none to resume.

    A checkpoint that cannot be read (truncated, empty, not a checkpoint) or that was
    written for other parameters is moved aside with a warning naming it (``set_aside``),
    so the run starts afresh instead of failing on every rerun or silently overwriting it.
    """
    if not path or not os.path.exists(path):
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            if meta.get("hash") != parameters_hash(scene):
                changed = _changed_parameters(meta["params"], scene.p) if "params" in meta else ""
                set_aside(path, "other-parameters", scene, "was written by a run with other parameters"
                          + (f" ({changed})" if changed else ""))
                return None
            sysd = {k[5:]: z[k] for k in z.files if k.startswith("sys__")}
            m = {k[3:]: z[k].copy() for k in z.files if k.startswith("m__")}
            check_state_dict(sysd)
            if "step" not in meta or "geometry" not in meta:
                raise KeyError("no step or geometry")
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError, TypeError) as e:
        detail = str(e).split(". ")[0][:100]
        set_aside(path, "corrupt", scene, f"cannot be read ({type(e).__name__}: {detail})")
        return None
    return sysd, m, meta


def run_scene(scene, out=None, checkpoint=None, checkpoint_every=300.0, progress=True,
              progress_every=10.0, command=None, abort_after_steps=None):
    """Run ``scene`` to completion and return the output ``xarray.Dataset`` (written to ``out`` if given).

    ``checkpoint``: path of the checkpoint file (default ``out + '.ckpt.npz'``; None
    and no ``out``: no checkpoints). ``abort_after_steps`` raises KeyboardInterrupt
    after that many steps of this invocation, right after a checkpoint (tests).

    Equilibration: ``equilibration="fixed"`` runs ``EQUILIBRATION_CHUNKS`` chunks of
    ``equilibrate / EQUILIBRATION_CHUNKS`` collisions per particle; ``"detect"`` runs chunks of
    ``equilibrate / DETECT_CHUNKS`` (``equilibrate`` is then the cap) until the scene's
    stationarity test passes (``Scene.stationarity_values``, ``precision.stationary_since``),
    after ``DETECT_MIN_CHUNKS`` at least. Measurement: ``blocks x samples`` samples, or with a
    ``target_error`` as many as the headline's validated relative error needs
    (``Scene.headline``), from ``min_collisions`` up to ``max_collisions`` per particle,
    checked at least twice per block. Every decision is a function of the run's own data, so
    a resumed run takes the same ones.
    """
    import xarray as xr

    if checkpoint is None and out is not None:
        checkpoint = out + ".ckpt.npz"
    p = scene.p
    cpu0 = time.process_time()
    wall0 = time.monotonic()
    plan = Plan(scene)

    restored = load_checkpoint(checkpoint, scene)
    system = None
    if restored is not None:
        sysd, m, meta = restored
        geometry = scene.geometry()
        extra = {k: meta[k] for k in meta if k not in META_KEYS}
        try:
            scene.restore_geometry(meta["geometry"])
            equilibrating = not extra.get("eq_done", False)
            r_now = scene.equilibration_r if (equilibrating and scene.equilibration_r is not None) else p["r"]
            system = HardDiskSystem.from_state_dict(sysd, scene.Lx, scene.Ly, scene.boundaries, scene.g,
                                                    r_now, p["tc"], p["seed"],
                                                    moments=getattr(scene, "moments", False))
            if "eq_chunks" not in extra:
                raise KeyError("no eq_chunks (a checkpoint of another runner)")
        except (ValueError, KeyError, IndexError, TypeError) as e:
            scene.restore_geometry(geometry)
            set_aside(checkpoint, "corrupt", scene, f"cannot be restored ({type(e).__name__}: {e})")
            system = None
        else:
            print(f"[{scene.name}] resumed from {checkpoint} at step {meta['step']}", file=sys.stderr, flush=True)
    if system is None:
        system = scene.build()
        if scene.equilibration_r is not None:
            system.set_restitution(scene.equilibration_r)
        m = {}
        extra = dict(cpu_before=0.0, wall_before=0.0, dt_sample=None, t_equil_end=None,
                     coll_equil_end=None, events_equil_end=None, n_actual=system.N,
                     eq_chunks=0, eq_done=False, eq_probe=None, eq_values={}, eq_test=None,
                     n_samples=0, next_check=None, stop=None, checks=0, rel_err=None)
    prog = Progress(scene.name, every=progress_every, enabled=progress, collisions_start=system.pair_collisions)
    # between chunks of one step's event loop: progress goes on even where simulated time stalls
    now = {"done": 0.0, "phase": "measure" if extra["eq_done"] else "equilibrate"}
    system.chunk_callback = lambda t: prog.update(now["done"], system.pair_collisions, t, now["phase"])
    last_ckpt = time.monotonic()
    steps_this_run = 0
    coll0 = system.pair_collisions - plan.collisions_done(extra)
    while extra["stop"] is None:
        if not extra["eq_done"]:
            plan.equilibration_step(scene, system, extra)
            if extra["eq_done"]:
                m = plan.start_measurement(scene, system, extra)
            phase = "equilibrate"
        else:
            plan.measurement_step(scene, system, m, extra)
            phase = "measure"
        steps_this_run += 1
        done = plan.fraction_done(system.pair_collisions - coll0, extra)
        now.update(done=min(done, 0.999), phase="measure" if extra["eq_done"] else "equilibrate")
        prog.update(now["done"], system.pair_collisions, system.time, phase)
        running = extra["stop"] is None
        due = checkpoint and (time.monotonic() - last_ckpt >= checkpoint_every)
        if checkpoint and running and (due or abort_after_steps is not None):
            ex = dict(extra, cpu_before=extra["cpu_before"] + time.process_time() - cpu0,
                      wall_before=extra["wall_before"] + time.monotonic() - wall0)
            save_checkpoint_or_warn(checkpoint, scene, system, m, plan.step(extra), ex)
            last_ckpt = time.monotonic()
        if abort_after_steps is not None and steps_this_run >= abort_after_steps and running:
            raise KeyboardInterrupt(f"aborted after {steps_this_run} steps (test hook)")
    prog.update(1.0, system.pair_collisions, system.time, "done", force=True)

    n_meas = extra["n_samples"]
    m = plan.truncate(m, n_meas)
    blocks = [(a, b) for a, b in _blocks(n_meas, p["blocks"])]
    data_vars, attrs = scene.finish(system, m, blocks)
    cpu = extra["cpu_before"] + time.process_time() - cpu0
    wall = extra["wall_before"] + time.monotonic() - wall0
    counters = system.counters()
    g_attrs = dict(
        scene=scene.name, package_version=__version__, seed=p["seed"], N=system.N, r=p["r"], g=scene.g,
        Lx=scene.Lx, Ly=scene.Ly, tc=p["tc"],
        boundary_x="periodic" if scene.boundaries.periodic_x else f"{scene.boundaries.x_low}/{scene.boundaries.x_high}",
        boundary_y="periodic" if scene.boundaries.periodic_y else f"{scene.boundaries.y_low}/{scene.boundaries.y_high}",
        collisions=counters["pair_collisions"],
        collisions_measured=counters["pair_collisions"] - extra["coll_equil_end"],
        collisions_per_particle_measured=(counters["pair_collisions"] - extra["coll_equil_end"]) / system.N,
        events=counters["events"], events_measured=counters["events"] - extra["events_equil_end"],
        stale_events=counters["stale_events"], wall_events=counters["wall_events"],
        tc_elastic_collisions=counters["tc_elastic_collisions"],
        cpu_seconds=cpu, wall_seconds=wall,
        collisions_per_cpu_second=counters["pair_collisions"] / cpu if cpu > 0 else np.nan,
        t_equilibration=extra["t_equil_end"], t_measurement=system.time - extra["t_equil_end"],
        dt_sample=extra["dt_sample"], blocks=p["blocks"], samples_per_block=n_meas / p["blocks"],
        samples=n_meas, **plan.attrs(extra, system.N),
        command=command or " ".join(sys.argv),
        created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        parameters=json.dumps(scene.p, sort_keys=True, default=str),
        units_convention="d = m = k_B = 1; time unit tau = d sqrt(m / T_unit), T in units of T_unit",
    )
    g_attrs.update(attrs)
    g_attrs = {k: (v if v is not None else "none") for k, v in g_attrs.items()}
    ds = xr.Dataset(data_vars, attrs=g_attrs)
    if out is not None:
        write_netcdf_atomic(ds, out)
        if checkpoint and os.path.exists(checkpoint):
            os.remove(checkpoint)
    return ds


def _blocks(n, nb):
    from ..estimators.blocks import split_blocks
    return split_blocks(n, nb)
