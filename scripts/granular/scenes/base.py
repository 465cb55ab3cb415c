"""What every scene shares: its parameters, validation, and the measurement protocol.

A scene builds only the system its figure needs (boundaries, gravity, thermal
walls) and records only its own observables. The runner (``runner.py``) drives
any scene through equilibration, sampling, checkpoints and output.
"""
import numpy as np

from ..engine import Boundaries, footprint
from ..engine.initial import NU_C, lattice_shape, triangular, validate_area_fraction

COMMON_DEFAULTS = dict(N=2000, seed=1, collisions=200.0, equilibrate=50.0, blocks=20, samples=10,
                       tc=0.0, bins=None, equilibration="fixed", target_error=None, min_collisions=None,
                       max_collisions=None)
#: how an equilibration ends: after its length, or when the scene's stationarity test passes (its length the cap)
EQUILIBRATIONS = ("fixed", "detect")
#: with a target error: the longest measurement when none is given (collisions per particle), and the
#: fraction of the maximum measured at least when no minimum is given
DEFAULT_MAX_COLLISIONS = 1.0e4
MIN_FRACTION_OF_MAX = 0.02


def measurement_samples_max(p):
    """Samples a measurement may take: ``blocks x samples``, or with a target error as many as
    ``max_collisions`` needs at the sampling interval that ``collisions`` (the minimum) sets."""
    n = p["blocks"] * p["samples"]
    if p.get("target_error") is None:
        return n
    return int(np.ceil(n * float(p["max_collisions"]) / float(p["collisions"])))




MIN_N = 16
#: the engine indexes particles (neighbour lists, event tree) with 32-bit integers
MAX_N = 2 ** 30
#: a scene built on a strain-free lattice rounds N to whole rows and layers; a request further
#: off than this (a very flat or very tall box) is refused rather than silently changed
N_TOLERANCE = 0.10
#: measurement bytes per sample besides profiles: the scenes' time series (8 float64)
SERIES_BYTES_PER_SAMPLE = 64


class ParameterError(ValueError):
    """A scene parameter is invalid; the message names it."""


def check_positive(params, name, integer=False, allow_zero=False):
    v = params[name]
    try:
        fv = float(v)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}={v!r}: must be a number") from None
    ok = np.isfinite(fv) and (fv >= 0 if allow_zero else fv > 0)
    if not ok:
        raise ParameterError(f"{name}={v!r}: must be {'>= 0' if allow_zero else '> 0'}")
    if integer and fv != int(fv):
        raise ParameterError(f"{name}={v!r}: must be an integer")


def check_restitution(r, scene=""):
    """r in (0, 1]; ParameterError naming r (also when it is missing: a scene without a default)."""
    if r is None:
        raise ParameterError(f"r: the {scene + ' ' if scene else ''}scene needs --r, the restitution coefficient "
                             "in (0, 1]")
    try:
        r = float(r)
    except (TypeError, ValueError):
        raise ParameterError(f"r={r!r}: must be a number") from None
    if not (np.isfinite(r) and 0.0 < r <= 1.0):
        raise ParameterError(f"r={r}: the restitution coefficient must lie in (0, 1]")


#: the engine counts pair collisions and events in 64-bit integers (2^63 = 9.2e18); a run plans
#: at most this many pair collisions, leaving room for the several events each one costs
MAX_PAIR_COLLISIONS = 1e18


def check_run_length(p):
    """Refuse a run whose planned pair collisions, N x (equilibrate + collisions, or max_collisions
    with a target error), the engine's 64-bit counters cannot hold (names the longer length)."""
    length = "max_collisions" if p.get("target_error") is not None else "collisions"  # a target: its longest
    planned = p["N"] * (float(p["equilibrate"]) + float(p[length]))
    if planned <= MAX_PAIR_COLLISIONS:
        return
    name = length if float(p[length]) >= float(p["equilibrate"]) else "equilibrate"
    raise ParameterError(
        f"{name}={p[name]:g}: N x (equilibrate + collisions) = {planned:.3g} pair collisions, beyond the "
        f"{MAX_PAIR_COLLISIONS:.0e} the engine's 64-bit counters hold; "
        f"--collisions and --equilibrate count collisions per particle")


#: hard disks have no energy scale: a temperature only sets the time unit, so nothing is lost by
#: keeping it near 1; beyond this range T^1.5 and T^-1/2 (heat loss, event times, Haff's law) leave
#: the double-precision range in a run's sums
TEMPERATURE_RANGE = (1e-100, 1e100)
TEMPERATURES = ("T0", "T_hot", "T_cold", "T_wall", "T_wall_start")


def check_temperature_range(p):
    """A positive temperature parameter outside TEMPERATURE_RANGE is refused, naming it (the
    scenes' own checks refuse zero, negative and non-finite values)."""
    lo, hi = TEMPERATURE_RANGE
    for name in TEMPERATURES:
        try:
            v = float(p.get(name))
        except (TypeError, ValueError):
            continue
        if np.isfinite(v) and v > 0 and not lo <= v <= hi:
            raise ParameterError(f"{name}={v:g}: a temperature must lie in [{lo:g}, {hi:g}] (hard disks have no "
                                 "energy scale: it only sets the time unit, and far from 1 the run's sums of "
                                 "T^1.5 leave the floating-point range); use a value near 1")


def check_area_fraction(nu, name="nu"):
    try:
        validate_area_fraction(float(nu), name)
    except ValueError as e:
        raise ParameterError(str(e)) from None


def _mean_area(p):
    """Box area N pi/4 / nu for a valid nu, else None (validate() rejects the nu later)."""
    try:
        nu = float(p.get("nu"))
    except (TypeError, ValueError):
        return None
    if not (np.isfinite(nu) and 0.0 < nu < NU_C):
        return None
    return p["N"] * np.pi / 4.0 / nu


def estimate_memory(scene):
    """Peak bytes of ``scene``'s run from its parameters alone (nothing allocated), as
    ``footprint.run_bytes``'s dict (disks, box, samples); None when nu is invalid (validate() says so)."""
    p = scene.p
    area = _mean_area(p)
    if area is None:
        return None
    n_samples = measurement_samples_max(p)
    per_sample = SERIES_BYTES_PER_SAMPLE
    if scene.records_profiles:
        try:
            aspect, width = float(p.get("aspect", 1.0)), float(p["bin_width"])
        except (TypeError, ValueError):
            aspect, width = np.nan, np.nan
        # an invalid aspect or bin width counts nothing here: validate() names it
        height = np.sqrt(area * aspect) if np.isfinite(aspect) and aspect > 0 else 0.0
        bins = p["bins"] or (max(8.0, height / width) if np.isfinite(width) and width > 0 else 0.0)
        per_sample += 8 * 4 * bins + 4 * scene.fine_bins_per_d * height
    # a lattice may hold up to N_TOLERANCE more disks than asked for
    n = p["N"] * (1.0 + N_TOLERANCE) if _lattice_walls(scene) is not False else p["N"]
    return footprint.run_bytes(n, area, n_samples, per_sample)


def check_memory(scene, available=None):
    """Refuse a run whose estimated memory exceeds what the machine has available (names N)."""
    parts = estimate_memory(scene)
    have = footprint.available_bytes() if available is None else available
    if parts is None or have is None or sum(parts.values()) <= have:
        return
    p = scene.p
    h = footprint.human
    biggest = max(parts, key=parts.get)
    advice = {"disks": f"use a smaller N (about N = {int(have / (parts['disks'] / p['N']))} fits)",
              "box": f"at nu={p.get('nu')} the box is so dilute that its cells need most of it: raise nu or lower N",
              "samples": "use fewer --blocks x --samples" + (", or fewer --bins" if scene.records_profiles else "")}
    raise ParameterError(
        f"N={p['N']}: the run needs about {h(sum(parts.values()))} of memory ({h(parts['disks'])} for the "
        f"disks, {h(parts['box'])} for the box's cells, {h(parts['samples'])} for "
        f"{p['blocks'] * p['samples']} samples), more than the {h(have)} available; {advice[biggest]}")


def _lattice_walls(scene):
    """``triangular``'s walls_along for a scene built on a lattice; False for one that is not."""
    return {"periodic": None, "x": "x", "y": "y"}.get(scene.lattice_walls, False)


def check_lattice_size(scene):
    """A strain-free lattice holds N only to whole rows and layers; refuse a request it misses by more
    than N_TOLERANCE (naming both numbers) instead of running another N. Counts, allocates nothing."""
    p = scene.p
    walls = _lattice_walls(scene)
    area = _mean_area(p)
    try:
        aspect = float(p.get("aspect", 1.0))
    except (TypeError, ValueError):
        return
    if walls is False or area is None or not (np.isfinite(aspect) and aspect > 0):
        return  # no lattice, or validate() rejects nu or the aspect ratio
    N, nu = p["N"], float(p["nu"])
    rows, layers = lattice_shape(N, nu, aspect, walls)
    if abs(rows * layers - N) <= N_TOLERANCE * N:
        return
    got = rows * layers
    hints = []
    if np.prod(lattice_shape(got, nu, aspect, walls)) == got:
        hints.append(f"ask for N={got}")
    if not 0.5 <= aspect <= 2.0:
        hints.append("choose an aspect ratio closer to 1")
    raise ParameterError(
        f"N={N}: at aspect={p.get('aspect')} the strain-free lattice ({layers} layers of {rows}) holds {got} "
        f"disks, {100 * abs(got - N) / N:.0f}% off (a scene honours N within {100 * N_TOLERANCE:.0f}%)"
        + ("; " + " or ".join(hints) if hints else ""))


def virial_probe(system):
    """The stationarity probe of an elastic periodic box with moments (eos, helfand): time, virial, T."""
    wxx, wyy = system.virial()
    return dict(t=float(system.time), W=0.5 * float(wxx + wyy), T=float(system.temperature()))


def virial_chunk_Z(before, after, N):
    """Z of an equilibration chunk from the virial's increment, 1 + dW / (N T dt) (``virial_probe``s)."""
    return {"Z": 1.0 + (after["W"] - before["W"]) / ((after["t"] - before["t"]) * N * after["T"])}


class Scene:
    """Base class. Subclasses set ``name``, ``defaults`` and implement the hooks."""
    name = ""
    defaults = {}
    #: restitution during equilibration (None: the run's r)
    equilibration_r = None
    #: the strain-free lattice the scene starts from: "periodic", "x" or "y" (walls across that
    #: direction), "" for none (the disks are placed another way)
    lattice_walls = ""
    #: fine count bins per diameter of height recorded per sample (memory estimate)
    fine_bins_per_d = 0.0
    #: the system accumulates transport moments (virial, Helfand moment): a resumed run rebuilds it so
    moments = False

    @property
    def records_profiles(self):
        """Scenes with a profile bin width record n(y), T(y) per sample."""
        return "bin_width" in self.defaults

    def __init__(self, check_memory_here=True, **params):
        """Validate ``params`` (ParameterError naming the first bad one); ``check_memory_here=False``
        skips the comparison with this machine's free memory (a config checked for other machines).
        Options that one scene lets win over another by design leave a line in ``warnings``, which
        the command line prints before the run starts."""
        self.warnings = []
        unknown = set(params) - set(self.allowed())
        if unknown:
            raise ParameterError(f"unknown parameter(s) for scene {self.name}: {', '.join(sorted(unknown))}")
        p = dict(COMMON_DEFAULTS)
        p.update(self.defaults)
        p.update({k: v for k, v in params.items() if v is not None})
        self.p = p
        for name in ("N", "blocks", "samples"):
            check_positive(p, name, integer=True)
        p["N"], p["blocks"], p["samples"] = int(p["N"]), int(p["blocks"]), int(p["samples"])
        if p["N"] < MIN_N:
            raise ParameterError(f"N={p['N']}: too few disks for a box with walls or periodic images (need N >= {MIN_N})")
        if p["N"] > MAX_N:
            raise ParameterError(f"N={p['N']}: the engine indexes disks with 32-bit integers (need N <= 2^30 = {MAX_N})")
        if p["blocks"] < 2:
            raise ParameterError(f"blocks={p['blocks']}: need at least 2 blocks for an error bar")
        self._check_lengths(params)
        check_positive(p, "equilibrate", allow_zero=True)
        check_positive(p, "tc", allow_zero=True)
        check_positive(p, "seed", integer=True, allow_zero=True)
        p["seed"] = int(p["seed"])
        if p["seed"] >= 2 ** 63:
            raise ParameterError(f"seed={p['seed']}: must be below 2^63 (it is stored as a 64-bit integer)")
        check_run_length(p)
        check_restitution(p["r"], self.name)
        if p.get("bins") is not None:
            check_positive(p, "bins", integer=True)
            p["bins"] = int(p["bins"])
        self.validate()
        check_temperature_range(p)
        self._warn_bins_override(params)
        # before lay_out(): building the lattice there already allocates arrays of N
        check_lattice_size(self)
        if check_memory_here:
            check_memory(self)
        self.lay_out()

    def _warn_bins_override(self, given):
        """--bins with --bin-width: the count wins by design (the width is left unused); say so."""
        if given.get("bins") is not None and given.get("bin_width") is not None and self.records_profiles:
            self.warnings.append(f"bins={self.p['bins']} sets the profile bins, so bin_width={given['bin_width']:g} "
                                 "is not used; give one of the two")

    def _check_lengths(self, given):
        """A fixed measurement (``collisions``) or a target error with a maximum length (``max_collisions``;
        ``collisions`` is then the minimum), not a fixed length and a target at once; how equilibration ends."""
        p = self.p
        if p["equilibration"] not in EQUILIBRATIONS:
            raise ParameterError(f"equilibration={p['equilibration']!r}: choose one of {', '.join(EQUILIBRATIONS)}")
        given = {k for k, v in given.items() if v is not None}
        if p["target_error"] is None:
            for k in ("min_collisions", "max_collisions"):
                if p[k] is not None:
                    raise ParameterError(f"{k}={p[k]}: a minimum or maximum length is for a run with a target "
                                         "error (--target-error); a fixed run takes --collisions")
            check_positive(p, "collisions")
            return
        check_positive(p, "target_error")
        if not float(p["target_error"]) < 1.0:
            raise ParameterError(f"target_error={p['target_error']}: a relative standard error below 1")
        if "collisions" in given:
            raise ParameterError(f"collisions={p['collisions']}: give a fixed length (--collisions) or a target "
                                 "error (--target-error, with --max-collisions and optionally --min-collisions), not both")
        if p["max_collisions"] is None:
            p["max_collisions"] = DEFAULT_MAX_COLLISIONS
        check_positive(p, "max_collisions")
        if p["min_collisions"] is None:
            p["min_collisions"] = MIN_FRACTION_OF_MAX * float(p["max_collisions"])
        check_positive(p, "min_collisions")
        if float(p["min_collisions"]) > float(p["max_collisions"]):
            raise ParameterError(f"min_collisions={p['min_collisions']}: above max_collisions={p['max_collisions']}")
        # the measurement's sampling interval and its first blocks are those of a run of the minimum length
        p["collisions"] = float(p["min_collisions"])
        if not self.has_headline():
            raise ParameterError(f"target_error={p['target_error']}: the {self.name} scene has no headline "
                                 "estimator to stop on (docs/precision.md)")

    def has_headline(self):
        """Whether this scene (with these parameters) can stop on its headline's error (``headline``)."""
        return type(self).headline is not Scene.headline

    def headline(self, m, n, blocks):
        """(value, standard error) of the scene's headline quantity from the first ``n`` samples of
        measurement ``m`` in ``blocks``: the estimator of its output (``estimators.measures``)."""
        raise NotImplementedError

    # -- detected equilibration (runner.Plan) ----------------------------------------------------
    def stationarity_probe(self, system):
        """A snapshot of the counters at the end of an equilibration chunk (a dict of floats, kept in
        the checkpoint), or None for a scene without a stationarity test."""
        return None

    def stationarity_values(self, before, after):
        """{name: value} for one chunk from the probes at its start and end: the series whose drift
        the runner tests."""
        return {}

    def stationarity_ready(self, values):
        """The scene's own condition besides the drift tests (``values``: every series so far)."""
        return bool(values)

    @classmethod
    def allowed(cls):
        return set(COMMON_DEFAULTS) | set(cls.defaults)

    # hooks -------------------------------------------------------------------
    def validate(self):
        """Scene-specific checks of the parameters alone; raise ParameterError naming the parameter."""

    def lay_out(self):
        """The box, its boundaries, gravity and the starting lattice (or positions), with the checks
        that need them (a box too small, fit windows that overlap); ParameterError naming the parameter."""

    def lay_out_periodic(self):
        """The strain-free triangular lattice of (N, nu, aspect) filling a periodic box, no gravity."""
        p = self.p
        self.lattice = triangular(p["N"], float(p["nu"]), float(p["aspect"]))
        self.Lx, self.Ly = self.lattice.Lx, self.lattice.Ly
        if min(self.Lx, self.Ly) < 3.0:
            raise ParameterError(f"N={p['N']}: the periodic box is smaller than 3 diameters")
        self.boundaries = Boundaries()
        self.g = 0.0

    def build(self):
        """Return the initial HardDiskSystem."""
        raise NotImplementedError

    def geometry(self):
        """What a resumed run needs to rebuild the box (set by build() where it is adjusted)."""
        return dict(Lx=float(self.Lx), Ly=float(self.Ly))

    def restore_geometry(self, geometry):
        self.Lx, self.Ly = geometry["Lx"], geometry["Ly"]

    def equilibrate_chunk(self, system, chunk, n_collisions):
        """Advance one of the runner's equilibration chunks (``chunk`` = 0, 1, ...) by about
        ``n_collisions`` pair collisions. A scene that steers a parameter during equilibration
        (the Leidenfrost wall-temperature feedback) overrides this; whatever it changes must be
        in :meth:`geometry` so that a resumed run continues bit-identically."""
        system.advance_collisions(n_collisions)

    def start_measurement(self, system, n_samples):
        """Return a dict of preallocated arrays (row 0 = state at the start of measurement)."""
        raise NotImplementedError

    def first_sample(self, system, m, **origins):
        """Start measurement ``m`` now: the clock and each cumulative counter in ``origins``
        (name -> its value now) count from here; records sample 0 and returns m."""
        m["t_start"] = np.array(system.time)
        m.update({k: np.array(v) for k, v in origins.items()})
        self.sample(system, m, 0)
        return m

    @staticmethod
    def elapsed(system, m):
        """Simulated time since the start of measurement ``m``."""
        return system.time - float(m["t_start"])

    def sample(self, system, m, k):
        """Record sample k (1..n_samples) into m."""
        raise NotImplementedError

    def finish(self, system, m, blocks):
        """Return (data_vars, attrs) for the output dataset."""
        raise NotImplementedError

    @property
    def nu_c(self):
        return NU_C
