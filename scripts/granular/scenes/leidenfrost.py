"""The granular Leidenfrost state (Figs. 5-7).

Periodic in x; a thermal wall at y = 0 (temperature T_wall), an elastic lid at
y = H = Ly; gravity -g y; r < 1.

The run is specified either by its hydrodynamic parameters or by the box itself:

* (R, F, f), r and N (or the aspect ratio H/L instead of N): H = sqrt(R / (1 - r)),
  mean area fraction f nu_c, L from N. F = g H / T_b fixes the gas temperature next to
  the wall, T_b; g defaults to F / H (then T_b = 1, the unit of temperature). Without an
  explicit T_wall, the equilibration steers the wall temperature until the measured T_b
  gives F within ``F_tol`` or its own error (``wall_feedback``), then freezes it for the
  measurement; the output records the wall temperature found, the iterations and the
  F reached in equilibration. An explicit T_wall is used as given.
* nu, aspect, g and T_wall (no feedback).

Measured: time-averaged n(y), T(y) in the laboratory frame and in the frame moving with
the centre of mass (each sample shifted by the centre-of-mass displacement, velocities
taken relative to the centre-of-mass velocity: what remains of the cluster's smooth top
and of its temperature once the oscillation is removed); per-block profiles of both
(any derived quantity gets a block error); the gas temperature T_b in the first bin
above the wall (the hydrodynamic boundary condition: there is a temperature jump at a
thermal wall); the centre-of-mass height and velocity over time (the cluster
oscillates); the final positions for a snapshot; and the run's hydrodynamic
parameters, R = (1 - r) H^2, F = g H / T_b, f = nu_mean / nu_c.

Profiles are summed per block, not stored per sample, so a run can take many samples:
T_b comes from the few gas disks in the first bin, and its error falls with the number
of independent samples, i.e. with sampling as often as the bin's occupants renew.
"""
import numpy as np

from .. import leidenfrost_parameters
from ..engine import Boundaries, HardDiskSystem
from ..engine.initial import fill_box, thermal_velocities
from . import profiles
from .base import ParameterError, Scene, check_area_fraction, check_positive
from ..estimators import measures
from ..estimators.blocks import block_mean, split_blocks
from ..estimators.profiles import block_profiles, nan_block_mean
from .runner import DETECT_CHUNKS, EQUILIBRATION_CHUNKS, Plan
from .wall_feedback import INITIAL_RATIO, WallFeedback

#: fraction of an equilibration chunk run before the feedback's samples start (the gas next to
#: the wall follows a change of T_wall within a few of its collision times, far less than this)
PROBE_START = 0.05
#: sub-blocks per chunk for the feedback's error of T_b
PROBE_BLOCKS = 10
#: sub-blocks per measurement block at most (see Leidenfrost.sub_blocks_per_block)
SUB_BLOCKS = 10
#: the co-moving profiles extend this far (in H) below 0 and above H: the shifted positions
COMOVING_MARGIN = 0.25

FEEDBACK_SIDE = "y_low"
#: T_b is measured in the first bin: it must be thin next to the gas layer it samples, at most this
#: fraction of the box (the scene's own default has at least this many bins) ...
MIN_BINS = 8
#: ... and at most this fraction of the gas's scale height at the wall, T_b / (m g) = H / F
MAX_FIRST_BIN_PER_SCALE_HEIGHT = 0.5


class Leidenfrost(Scene):
    name = "leidenfrost"
    defaults = dict(nu=None, r=None, g=None, T_wall=None, aspect=None, bin_width=2.0,
                    resample_tangential=False, R=None, F=None, f=None, F_tol=0.01, probe_samples=400,
                    T_wall_start=None)

    def __init__(self, **params):
        # which of N / aspect the user gave decides how the box follows from (R, f)
        self._given = {k for k, v in params.items() if v is not None}
        super().__init__(**params)

    def validate(self):
        p = self.p
        if p["r"] is None:
            raise ParameterError("r: the leidenfrost scene needs --r")
        for k in ("bin_width", "F_tol"):
            check_positive(p, k)
        check_positive(p, "probe_samples", integer=True)
        if p["probe_samples"] < 2 * PROBE_BLOCKS:
            raise ParameterError(f"probe_samples={p['probe_samples']}: need at least {2 * PROBE_BLOCKS}")
        if float(p["r"]) >= 1.0:
            raise ParameterError(f"r={p['r']}: the Leidenfrost state needs inelastic collisions (r < 1)")

    def lay_out(self):
        """The box (from nu, or from R and f), gravity, the wall temperature or its feedback, the
        profile bins and the initial positions."""
        p = self.p
        if p["R"] is not None or p["f"] is not None:
            self._box_from_hydro()
        else:
            self._box_from_nu()
        self.F_target = None
        if p["F"] is not None:
            check_positive(p, "F")
            self.F_target = float(p["F"])
        if p["g"] is None:
            if self.F_target is None:
                raise ParameterError("g: the leidenfrost scene needs --g (or --F, which sets g = F / H)")
            p_g = self.F_target / self.Ly
        else:
            check_positive(p, "g")
            p_g = float(p["g"])
        self.g = p_g
        if p["T_wall"] is not None:
            check_positive(p, "T_wall")
            T0 = float(p["T_wall"])
            self.feedback = None
        elif self.F_target is not None:
            self.T_b_target = self.g * self.Ly / self.F_target
            T0 = self.T_b_target / INITIAL_RATIO
            if p["T_wall_start"] is not None:  # a warm start, e.g. the value a previous run found
                check_positive(p, "T_wall_start")
                T0 = float(p["T_wall_start"])
            chunks = DETECT_CHUNKS if p["equilibration"] == "detect" else EQUILIBRATION_CHUNKS
            # the transient (the lattice's melt and the cluster's first rise) is the first fifth of the
            # equilibration however it is chunked: 2 of 10 chunks, 8 of 40
            self.feedback = WallFeedback(self.T_b_target, T0, tol=float(p["F_tol"]), n_chunks=chunks,
                                         skip=max(2, chunks // 5))
        else:
            raise ParameterError("T_wall: the leidenfrost scene needs --T-wall, or --F to find it by feedback")
        if p["T_wall_start"] is not None and self.feedback is None:
            raise ParameterError(f"T_wall_start={p['T_wall_start']}: a start value is for the feedback "
                                 "(with --F and without --T-wall)")
        self._set_wall(T0)
        nb = p["bins"] or max(MIN_BINS, int(round(self.Ly / p["bin_width"])))
        self.edges = np.linspace(0.0, self.Ly, nb + 1)
        self._check_first_bin()
        self._check_probe_samples()
        self._warn_fixed_wall()
        dy = self.edges[1] - self.edges[0]
        extra = int(np.ceil(COMOVING_MARGIN * self.Ly / dy))
        self.edges_co = np.linspace(-extra * dy, self.Ly + extra * dy, nb + 2 * extra + 1)
        try:
            self._positions = fill_box(p["N"], self.Lx, self.Ly)
        except ValueError as e:
            raise ParameterError(f"N={p['N']}: {e}") from None

    # -- checks of what the options mean together ----------------------------------
    def _check_first_bin(self):
        """T_b, the gas temperature next to the wall (the hydrodynamic boundary condition and what the
        feedback steers), is the first bin's: refuse a bin wider than H / MIN_BINS, or than
        MAX_FIRST_BIN_PER_SCALE_HEIGHT of the gas's scale height T_b / (m g) = H / F (a larger F leaves
        no gas layer under the cluster for the bin to measure)."""
        p = self.p
        width = self.edges[1] - self.edges[0]
        if not p["bins"] and float(p["bin_width"]) > width * (1 + 1e-9):
            self.warnings.append(f"bin_width={float(p['bin_width']):g} is wider than H/{MIN_BINS}: the profiles use "
                                 f"{MIN_BINS} bins of {width:.4g} d (the first, T_b's, must stay thin next to the gas)")
        if len(self.edges) - 1 < MIN_BINS:
            raise ParameterError(
                f"bins={p['bins']}: T_b is the temperature of the first bin above the thermal wall, the gas's "
                f"boundary condition; a first bin of {width:.3g} d (H/{len(self.edges) - 1}) mixes it with the gas "
                f"and the cluster above, where T falls by orders of magnitude (one bin makes T_b the whole box's "
                f"temperature); use at least {MIN_BINS} bins")
        if self.F_target is None:
            return
        scale = self.Ly / self.F_target
        if width > MAX_FIRST_BIN_PER_SCALE_HEIGHT * scale:
            F_max = MAX_FIRST_BIN_PER_SCALE_HEIGHT * self.Ly / width
            raise ParameterError(
                f"F={p['F']:g}: the gas next to the wall would have a scale height T_b/(m g) = H/F = {scale:.3g} d "
                f"(H = {self.Ly:.3g} d), less than twice the first bin that measures T_b ({width:.3g} d): no gas "
                f"layer is left to lift the cluster, beyond the levitation range; use F <= {F_max:.3g} at this "
                "bin width (--bin-width), or a taller box (R)")

    def _check_probe_samples(self):
        """The feedback's samples of T_b per equilibration chunk: at most one per pair collision of
        the chunk's sampled part (closer samples see the same gas again, and each costs O(N))."""
        p = self.p
        if self.feedback is None:
            return
        chunk = int(round(Plan(self).per_chunk))  # the runner's equilibration chunk (fixed or detected)
        room = chunk - max(1, int(round(PROBE_START * chunk)))
        if int(p["probe_samples"]) > room and "probe_samples" not in self._given and room >= 2 * PROBE_BLOCKS:
            # the default is for the workflow's long equilibrations: a short run samples each collision
            self.warnings.append(f"probe_samples={p['probe_samples']} (the default) is more than the {room} pair "
                                 f"collisions of an equilibration chunk's sampled part: the feedback takes {room}")
            p["probe_samples"] = room
        if int(p["probe_samples"]) > room:
            raise ParameterError(
                f"probe_samples={p['probe_samples']}: more feedback samples of T_b per equilibration chunk than "
                f"the chunk's sampled part has pair collisions ({room} of {chunk}); closer samples see the same gas "
                f"and each costs a pass over the N disks; use at most {room}, or a longer --equilibrate")

    def _warn_fixed_wall(self):
        """--T-wall with --F: the fixed wall wins (no feedback); F is only the value the run's F is
        compared with (and sets g = F / H where g is not given)."""
        p = self.p
        if self.feedback is None and self.F_target is not None:
            self.warnings.append(
                f"T_wall={p['T_wall']:g} fixes the wall temperature, so F={p['F']:g} is not steered: the run "
                "reports the F it reaches and its deviation from this request"
                + ("" if p["g"] is not None else f" (F sets g = F/H = {self.g:.4g})")
                + "; leave out --T-wall to find the wall temperature by feedback")

    # -- the box ------------------------------------------------------------------
    def _box_from_nu(self):
        p = self.p
        if p["nu"] is None:
            raise ParameterError("nu: the leidenfrost scene needs --nu (or --R and --f)")
        check_area_fraction(p["nu"])
        if p["aspect"] is None:
            p["aspect"] = 1.0
        check_positive(p, "aspect")
        area = p["N"] * np.pi / 4 / float(p["nu"])
        self.Ly = float(np.sqrt(area * float(p["aspect"])))
        self.Lx = area / self.Ly
        self._check_width()

    def _box_from_hydro(self):
        p = self.p
        for k in ("R", "f"):
            if p[k] is None:
                raise ParameterError(f"{k}: --R and --f go together (the box follows from R, f, r and N)")
        if p["nu"] is not None:
            raise ParameterError(f"nu={p['nu']}: give --f (nu = f nu_c) or --nu, not both")
        check_positive(p, "R")
        f = float(p["f"])
        if not 0.0 < f < 1.0:
            raise ParameterError(f"f={p['f']}: the filling nu_mean / nu_c must lie in (0, 1)")
        r = float(p["r"])
        if "aspect" in self._given and "N" not in self._given:
            check_positive(p, "aspect")
            H = leidenfrost_parameters.box_height(float(p["R"]), r)
            p["N"] = leidenfrost_parameters.disks_for_box(f, H, H / float(p["aspect"]))
        box = leidenfrost_parameters.box_for_case(float(p["R"]), f, r, p["N"])
        H, L, nu = box["H"], box["L"], box["nu"]
        if "aspect" in self._given and "N" in self._given:
            if abs(H / L / float(p["aspect"]) - 1.0) > 0.01:
                raise ParameterError(f"aspect={p['aspect']}: with R, f, r and N = {p['N']} the box has "
                                     f"H/L = {H / L:.4g}; give N or the aspect ratio, not both")
        p["nu"] = nu
        p["aspect"] = H / L
        self.Ly, self.Lx = H, L
        self._check_width()

    def _check_width(self):
        if self.Lx < 3.0:
            raise ParameterError(f"aspect={self.p['aspect']:.4g}: the box is narrower than 3 diameters "
                                 f"(L = {self.Lx:.3g}); use more disks")

    def _set_wall(self, T_wall):
        self.T_wall = float(T_wall)
        self.boundaries = Boundaries(y_low="thermal", y_high="elastic", T_y_low=self.T_wall,
                                     resample_tangential=bool(self.p["resample_tangential"]))

    # -- checkpoints: the feedback's state travels with the box ------------------------
    def geometry(self):
        g = dict(Lx=float(self.Lx), Ly=float(self.Ly), T_wall=self.T_wall)
        if self.feedback is not None:
            g["feedback"] = self.feedback.state()
        return g

    def restore_geometry(self, geometry):
        super().restore_geometry(geometry)
        self._set_wall(geometry["T_wall"])
        if "feedback" in geometry:
            self.feedback = WallFeedback.from_state(geometry["feedback"])

    # -- the run ------------------------------------------------------------------
    def build(self):
        p = self.p
        v = thermal_velocities(p["N"], self.T_wall, np.random.default_rng(p["seed"]))
        # the cluster bobs as a whole, and its particles would leave their shells with it: shells
        # that move with it (``HardDiskSystem.comoving_shells``) are left only by the motion within it
        return HardDiskSystem(self._positions, v, self.Lx, self.Ly, self.boundaries, g=self.g,
                              r=float(p["r"]), tc=p["tc"], seed=p["seed"], comoving_shells=True)

    def equilibrate_chunk(self, system, chunk, n_collisions):
        if self.feedback is None:
            system.advance_collisions(n_collisions)
            return
        # the first part of the chunk unsampled (the gas next to the wall follows the last change),
        # then samples of the first bin spread over the rest at a spacing from the collision rate
        n_relax = max(1, int(round(PROBE_START * n_collisions)))
        c0, t0 = system.pair_collisions, system.time
        system.advance_collisions(n_relax)
        rate = (system.pair_collisions - c0) / (system.time - t0) if system.time > t0 else np.nan
        if not np.isfinite(rate) or rate <= 0:
            raise RuntimeError("no collisions during equilibration: cannot space the feedback's samples")
        M = int(self.p["probe_samples"])
        dt = (n_collisions - n_relax) / (rate * M)
        w = self.edges[1] - self.edges[0]
        sums = np.zeros((PROBE_BLOCKS, 4))
        for k, (a, b) in enumerate(split_blocks(M, PROBE_BLOCKS)):
            for _ in range(b - a):
                system.advance_by(dt)
                sel = system.y < w
                vx, vy = system.vx[sel], system.vy[sel]
                sums[k] += (sel.sum(), vx.sum(), vy.sum(), float(np.dot(vx, vx) + np.dot(vy, vy)))
        T_new = self.feedback.chunk_done(chunk, [tuple(s) for s in sums])
        if T_new != self.T_wall:
            system.set_wall_temperature(FEEDBACK_SIDE, T_new)
            self._set_wall(T_new)

    def sub_blocks_per_block(self):
        """Sub-blocks of each block whose laboratory-frame profile sums are kept apart: the largest
        divisor of the samples per block up to SUB_BLOCKS, so that prefixes of the run (its error
        against run time) have profiles and blocks nest exactly."""
        s = int(self.p["samples"])
        return max(d for d in range(1, min(SUB_BLOCKS, s) + 1) if s % d == 0)

    def stationarity_probe(self, system):
        return dict(com=float(system.y.mean()))

    def stationarity_values(self, before, after):
        return {"com_height": after["com"]}

    def stationarity_ready(self, values):
        """The wall-temperature feedback has settled (``WallFeedback.settled``: no change in its last
        chunks, F within its tolerance and known to it); a fixed wall: the drift test alone."""
        return bool(values) and (self.feedback is None or self.feedback.settled)

    def start_measurement(self, system, n):
        nb, nc, nblk = len(self.edges) - 1, len(self.edges_co) - 1, self.p["blocks"]
        m = {f: np.zeros((nblk * self.sub_blocks_per_block(), nb)) for f in profiles.FIELDS}
        m.update({"co_" + f: np.zeros((nblk, nc)) for f in profiles.FIELDS})
        m.update(time=np.zeros(n + 1), com_height=np.zeros(n + 1), com_velocity=np.zeros(n + 1))
        m["t_start"] = np.array(system.time)
        self._record_com(system, m, 0)
        m["com_ref"] = np.array(m["com_height"][0])
        return m

    def _record_com(self, system, m, k):
        m["time"][k] = self.elapsed(system, m)
        m["com_height"][k] = system.y.mean()
        m["com_velocity"][k] = system.vy.mean()

    def _block(self, k):
        """(sub-block, block) of sample k (1..n): blocks of ``samples`` samples, the runner's layout."""
        s = int(self.p["samples"])
        block = (k - 1) // s
        return block * self.sub_blocks_per_block() + ((k - 1) % s) // (s // self.sub_blocks_per_block()), block

    def sample(self, system, m, k):
        self._record_com(system, m, k)
        sub, b = self._block(k)
        profiles.add_to_block(m, sub, system.y, system.vx, system.vy, self.edges)
        # co-moving frame: positions relative to the centre of mass's excursion from where it was at the
        # start of the measurement, velocities relative to its velocity (the horizontal one is zero)
        shift = m["com_height"][k] - float(m["com_ref"])
        profiles.add_to_block(m, b, system.y - shift, system.vx, system.vy - m["com_velocity"][k],
                              self.edges_co, prefix="co_")

    def finish(self, system, m, blocks):
        p = self.p
        H, L = self.Ly, self.Lx
        per_block = np.array([b - a for a, b in blocks], float)
        bin_area = (self.edges[1] - self.edges[0]) * L
        sub = self.sub_blocks_per_block()
        groups = [(j * sub, (j + 1) * sub) for j in range(len(blocks))]
        sub_samples = np.repeat(per_block / sub, sub)
        lab = {f: m[f] for f in profiles.FIELDS}
        st = measures.leidenfrost_state(lab, sub_samples, groups, self.edges, L, self.g, m["com_height"], blocks)
        n_blk, T_blk = st["n_blk"], st["T_blk"]
        v = profiles.profile_vars(self.edges, n_blk, T_blk)
        Tb, Tb_err, F, F_err = st["T_b"], st["T_b_err"], st["F"], st["F_err"]
        nu_mean = p["N"] * np.pi / 4 / (L * H)
        R = leidenfrost_parameters.heat_loss_parameter(float(p["r"]), H)
        com = m["com_height"]
        com_mean, com_err = st["com_mean"], st["com_mean_err"]
        v.update(self._comoving_vars(m, per_block, bin_area, float(com_mean)))
        for f in profiles.FIELDS:
            v[f"sub_block_{f}"] = (("sub_block", "y"), m[f], dict(
                units="1", long_name=f"{f.replace('_', ' of ')} of the disks in each bin, summed over the sub-block's samples"))
        v["sub_block_samples"] = (("sub_block",), sub_samples, dict(units="1", long_name="samples per sub-block"))
        v["y_top"] = ((), st["y_top"], dict(units="d", long_name="cluster top: upper half-maximum height of the mean area-fraction profile"))
        v["y_top_err"] = ((), st["y_top_err"], dict(units="d", long_name="jackknife standard error of y_top over blocks"))
        v["nu_peak"] = ((), st["nu_peak"], dict(units="1", long_name="peak of the mean area-fraction profile"))
        v["nu_peak_err"] = ((), st["nu_peak_err"], dict(units="1", long_name="block standard error of the peak bin's area fraction"))
        v["n_block"] = (("block", "y"), n_blk, dict(units="d^-2", long_name="number density per block"))
        v["T_block"] = (("block", "y"), T_blk, dict(units="m d^2 / tau^2", long_name="temperature per block"))
        # the feedback froze the wall where its model, from noisy chunks, put the request: a replica's wall,
        # hence its state, differs by the model's error at the frozen wall; a run's T_b and F carry it
        fb_rel = 0.0
        if self.feedback is not None:
            F_eq, F_eq_err = self.feedback.F_reached(self.F_target)
            fb_rel = float(F_eq_err / F_eq) if np.isfinite(F_eq_err) and F_eq else 0.0
        v["T_b"] = ((), float(Tb), dict(units="m d^2 / tau^2", long_name="gas temperature in the first bin above the thermal wall"))
        v["T_b_err"] = ((), float(Tb * np.hypot(Tb_err / Tb, fb_rel)), dict(
            units="m d^2 / tau^2", long_name="standard error of T_b: the measurement's and the wall feedback's (a replica's spread)"))
        v["T_b_err_measurement"] = ((), float(Tb_err), dict(units="m d^2 / tau^2", long_name="standard error of T_b from the measurement's blocks alone"))
        v["R"] = ((), float(R), dict(units="1", long_name="heat-loss parameter (1 - r) H^2 / d^2"))
        v["F"] = ((), float(F), dict(units="1", long_name="m g H / T_b"))
        v["F_err"] = ((), float(F * np.hypot(F_err / F, fb_rel)), dict(
            units="1", long_name="standard error of F: the measurement's and the wall feedback's (a replica's spread)"))
        v["F_err_measurement"] = ((), float(F_err), dict(units="1", long_name="standard error of F from the measurement's blocks alone (T_b)"))
        v["feedback_relative_error"] = ((), fb_rel, dict(units="1", long_name="relative error of the feedback's F at the frozen wall (0 without feedback)"))
        v["f"] = ((), float(leidenfrost_parameters.filling(nu_mean)), dict(units="1", long_name="mean area fraction over nu_c"))
        v["com_mean"] = ((), float(com_mean), dict(units="d", long_name="mean centre-of-mass height"))
        v["com_mean_err"] = ((), float(com_err), dict(units="d", long_name="standard error of the mean centre-of-mass height"))
        v["com_amplitude"] = ((), float(com.std()), dict(units="d", long_name="standard deviation of the centre-of-mass height over the run"))
        v["time"] = (("time",), m["time"], dict(units="tau", long_name="time since the start of measurement"))
        v["com_height"] = (("time",), com, dict(units="d", long_name="centre-of-mass height"))
        v["com_velocity"] = (("time",), m["com_velocity"], dict(units="d / tau", long_name="centre-of-mass vertical velocity"))
        v["snapshot_x"] = (("particle",), system.x.copy(), dict(units="d", long_name="final x positions"))
        v["snapshot_y"] = (("particle",), system.y.copy(), dict(units="d", long_name="final y positions"))
        nu_prof = v["nu_profile"][1]
        k = int(np.nanargmax(nu_prof))
        attrs = dict(nu=float(p["nu"]), H=H, L=L, aspect=H / L, T_wall=self.T_wall,
                     T_jump=float(self.T_wall - Tb), nu_max=float(nu_prof[k]), y_nu_max=float(v["y"][1][k]),
                     wall_feedback=int(self.feedback is not None))
        if self.F_target is not None:
            attrs.update(F_target=self.F_target, F_deviation=float(F / self.F_target - 1))
        if self.feedback is not None:
            v.update(self._feedback_vars())
            fb = self.feedback
            F_eq, F_eq_err = fb.F_reached(self.F_target)
            attrs.update(T_wall_initial=fb.T_wall_initial, feedback_iterations=fb.iterations,
                         feedback_converged=int(fb.converged), feedback_tol=fb.tol,
                         feedback_beta=float(fb.history[-1]["beta"]) if fb.history else np.nan,
                         F_equilibration=float(F_eq), F_equilibration_err=float(F_eq_err))
        return v, attrs

    def _comoving_vars(self, m, per_block, bin_area, com_mean):
        co = {f: m["co_" + f] for f in profiles.FIELDS}
        n_blk, T_blk = block_profiles(co, [(j, j + 1) for j in range(len(per_block))], bin_area, per_block)
        n, n_err = block_mean(n_blk)
        T, T_err = nan_block_mean(T_blk)
        # back to laboratory heights: the frame's origin sits at the mean centre of mass
        centres = 0.5 * (self.edges_co[1:] + self.edges_co[:-1]) + com_mean - float(m["com_ref"])
        a = dict(frame="co-moving with the centre of mass; heights shifted to the mean centre of mass")
        return {
            "y_co": (("y_co",), centres, dict(units="d", long_name="height of the co-moving bin centre", **a)),
            "n_co": (("y_co",), n, dict(units="d^-2", long_name="number density, co-moving frame", **a)),
            "n_co_err": (("y_co",), n_err, dict(units="d^-2", long_name="standard error of n_co")),
            "T_co": (("y_co",), T, dict(units="m d^2 / tau^2", long_name="temperature, co-moving frame", **a)),
            "T_co_err": (("y_co",), T_err, dict(units="m d^2 / tau^2", long_name="standard error of T_co")),
            "n_co_block": (("block", "y_co"), n_blk, dict(units="d^-2", long_name="n_co per block")),
            "T_co_block": (("block", "y_co"), T_blk, dict(units="m d^2 / tau^2", long_name="T_co per block")),
        }

    def _feedback_vars(self):
        h = self.feedback.history
        def col(key):
            return np.array([x[key] for x in h], float)
        return {
            "feedback_T_wall": (("chunk",), col("T_wall"), dict(units="m d^2 / tau^2", long_name="wall temperature during the equilibration chunk")),
            "feedback_T_b": (("chunk",), col("T_b_chunk"), dict(units="m d^2 / tau^2", long_name="T_b measured in the chunk")),
            "feedback_T_b_err": (("chunk",), col("T_b_chunk_err"), dict(units="m d^2 / tau^2", long_name="standard error of feedback_T_b")),
            "feedback_beta": (("chunk",), col("beta"), dict(units="1", long_name="fitted d ln T_b / d ln T_wall after the chunk")),
            "feedback_deviation": (("chunk",), col("deviation"), dict(units="1", long_name="predicted T_b / requested T_b - 1 after the chunk")),
            "feedback_deviation_err": (("chunk",), col("sigma"), dict(units="1", long_name="standard error of feedback_deviation")),
            "feedback_changed": (("chunk",), col("changed").astype(np.int8), dict(units="1", long_name="1 if T_wall was changed after the chunk")),
        }
