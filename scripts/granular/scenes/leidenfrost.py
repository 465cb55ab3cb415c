"""The granular Leidenfrost state (Figs. 5-7).

Periodic in x; a thermal wall at y = 0 (temperature T_wall), an elastic lid at
y = H = Ly; gravity -g y; r < 1. The box follows from N, the mean area fraction
and the aspect ratio H/L. Measured: time-averaged n(y), T(y); the gas
temperature T_b in the first bin above the wall (the hydrodynamic boundary
condition: there is a temperature jump at a thermal wall); the centre-of-mass
height over time (the cluster oscillates); the final positions for a snapshot;
and the hydrodynamic parameters of the run, R = (1 - r) H^2, F = g H / T_b,
f = nu_mean / nu_c.
"""
import numpy as np

from ..engine import Boundaries, HardDiskSystem
from ..engine.initial import NU_C, fill_box, thermal_velocities
from . import profiles
from .base import ParameterError, Scene, check_area_fraction, check_positive
from .stats import block_mean


class Leidenfrost(Scene):
    name = "leidenfrost"
    defaults = dict(nu=None, r=None, g=None, T_wall=None, aspect=1.0, bin_width=2.0,
                    resample_tangential=False)

    def validate(self):
        p = self.p
        for k in ("nu", "r", "g", "T_wall"):
            if p[k] is None:
                raise ParameterError(f"{k}: the leidenfrost scene needs --{k.replace('_', '-')}")
        check_area_fraction(p["nu"])
        for k in ("g", "T_wall", "aspect", "bin_width"):
            check_positive(p, k)
        area = p["N"] * np.pi / 4 / float(p["nu"])
        self.Ly = float(np.sqrt(area * p["aspect"]))
        self.Lx = area / self.Ly
        if self.Lx < 3.0:
            raise ParameterError(f"aspect={p['aspect']}: the box is narrower than 3 diameters")
        self.g = float(p["g"])
        self.boundaries = Boundaries(y_low="thermal", y_high="elastic", T_y_low=float(p["T_wall"]),
                                     resample_tangential=bool(p["resample_tangential"]))
        nb = p["bins"] or max(8, int(round(self.Ly / p["bin_width"])))
        self.edges = np.linspace(0.0, self.Ly, nb + 1)
        try:
            self._positions = fill_box(p["N"], self.Lx, self.Ly)
        except ValueError as e:
            raise ParameterError(f"N={p['N']}: {e}") from None

    def build(self):
        p = self.p
        v = thermal_velocities(p["N"], float(p["T_wall"]), np.random.default_rng(p["seed"]))
        return HardDiskSystem(self._positions, v, self.Lx, self.Ly, self.boundaries, g=self.g,
                              r=float(p["r"]), tc=p["tc"], seed=p["seed"])

    def start_measurement(self, system, n):
        m = profiles.allocate(n, len(self.edges) - 1)
        m.update(time=np.zeros(n + 1), com_height=np.zeros(n + 1))
        m["t_start"] = np.array(system.time)
        self.sample(system, m, 0)
        return m

    def sample(self, system, m, k):
        m["time"][k] = system.time - float(m["t_start"])
        m["com_height"][k] = system.y.mean()
        profiles.record(m, k, system.y, system.vx, system.vy, self.edges)

    def finish(self, system, m, blocks):
        p = self.p
        H, L = self.Ly, self.Lx
        bin_area = (self.edges[1] - self.edges[0]) * L
        n_blk, T_blk = profiles.block_profiles(m, blocks, bin_area)
        v = profiles.profile_vars(self.edges, n_blk, T_blk)
        Tb_blk = T_blk[:, 0]
        # a block whose first bin saw at most one disk has no temperature there: leave it out
        Tb, Tb_err = block_mean(Tb_blk[np.isfinite(Tb_blk)]) if np.isfinite(Tb_blk).sum() >= 2 else (np.nan, np.nan)
        nu_mean = p["N"] * np.pi / 4 / (L * H)
        R = (1 - float(p["r"])) * H * H
        F = self.g * H / Tb
        F_err = F * Tb_err / Tb
        com = m["com_height"]
        com_blk = np.array([com[a + 1:b + 1].mean() for a, b in blocks])
        com_mean, com_err = block_mean(com_blk)
        v["T_b"] = ((), float(Tb), dict(units="m d^2 / tau^2", long_name="gas temperature in the first bin above the thermal wall"))
        v["T_b_err"] = ((), float(Tb_err), dict(units="m d^2 / tau^2", long_name="standard error of T_b"))
        v["R"] = ((), float(R), dict(units="1", long_name="heat-loss parameter (1 - r) H^2 / d^2"))
        v["F"] = ((), float(F), dict(units="1", long_name="m g H / T_b"))
        v["F_err"] = ((), float(F_err), dict(units="1", long_name="standard error of F (from T_b)"))
        v["f"] = ((), float(nu_mean / NU_C), dict(units="1", long_name="mean area fraction over nu_c"))
        v["com_mean"] = ((), float(com_mean), dict(units="d", long_name="mean centre-of-mass height"))
        v["com_mean_err"] = ((), float(com_err), dict(units="d", long_name="standard error of the mean centre-of-mass height"))
        v["com_amplitude"] = ((), float(com.std()), dict(units="d", long_name="standard deviation of the centre-of-mass height over the run"))
        v["time"] = (("time",), m["time"], dict(units="tau", long_name="time since the start of measurement"))
        v["com_height"] = (("time",), com, dict(units="d", long_name="centre-of-mass height"))
        v["snapshot_x"] = (("particle",), system.x.copy(), dict(units="d", long_name="final x positions"))
        v["snapshot_y"] = (("particle",), system.y.copy(), dict(units="d", long_name="final y positions"))
        nu_prof = v["nu_profile"][1]
        k = int(np.nanargmax(nu_prof))
        attrs = dict(nu=float(p["nu"]), H=H, L=L, aspect=H / L, T_wall=float(p["T_wall"]),
                     T_jump=float(p["T_wall"] - Tb), nu_max=float(nu_prof[k]), y_nu_max=float(v["y"][1][k]))
        return v, attrs
