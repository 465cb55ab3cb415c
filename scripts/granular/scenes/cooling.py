"""Homogeneous free cooling (Fig. 2): periodic in x and y, r < 1, no gravity.

Haff's law T = T0 (1 + t/t0)^-2 makes T^-1/2 linear in t with slope A/2, where
dT/dt = -A T^1.5 and I = n A T^1.5 (energy per unit area is n T in 2D). Two
estimates of the rescaled loss I / ((1 - r) T^1.5) come out of each block: from
the slope of T^-1/2 (Haff) and from the energy dissipated in collisions divided
by the block's mean T^1.5 (direct). The equilibration is elastic, so the
measurement starts from an equilibrium state at T0.
"""
import numpy as np

from ..engine import HardDiskSystem
from ..engine.initial import thermal_velocities
from .base import ParameterError, Scene, check_area_fraction, check_positive
from ..estimators import measures
from .variables import add_scalar

T_UNIT = "m d^2 / tau^2"


class FreeCooling(Scene):
    name = "cooling"
    lattice_walls = "periodic"
    defaults = dict(nu=None, r=0.99999, aspect=1.0, T0=1.0, coarse=5.0)
    equilibration_r = 1.0

    def validate(self):
        p = self.p
        if p["nu"] is None:
            raise ParameterError("nu: the cooling scene needs an area fraction (--nu)")
        check_area_fraction(p["nu"])
        for k in ("aspect", "T0", "coarse"):
            check_positive(p, k)
        if p["r"] >= 1.0:
            raise ParameterError(f"r={p['r']}: free cooling needs r < 1")

    def lay_out(self):
        p = self.p
        self.lay_out_periodic()
        self.ncoarse = (max(1, int(self.Lx // p["coarse"])), max(1, int(self.Ly // p["coarse"])))

    def build(self):
        rng = np.random.default_rng(self.p["seed"])
        v = thermal_velocities(self.lattice.N, float(self.p["T0"]), rng)
        return HardDiskSystem(self.lattice.positions, v, self.Lx, self.Ly, self.boundaries,
                              r=float(self.p["r"]), tc=self.p["tc"], seed=self.p["seed"])

    def headline(self, m, n, blocks):
        nd = self.lattice.N / (self.Lx * self.Ly)
        r = measures.haff_cooling(m["time"], m["temperature"], m["dissipated"], nd, float(self.p["r"]), blocks)
        return r["I_haff"], r["I_haff_err"]

    def stationarity_probe(self, system):
        # the equilibration is elastic: the homogeneous state's density fluctuations at their level
        return dict(density_fluctuation=self._density_fluctuation(system))

    def stationarity_values(self, before, after):
        return {"density_fluctuation": after["density_fluctuation"]}

    def start_measurement(self, system, n):
        m = dict(time=np.zeros(n + 1), temperature=np.zeros(n + 1), dissipated=np.zeros(n + 1),
                 density_fluctuation=np.zeros(n + 1))
        return self.first_sample(system, m, d_start=system.dissipated_energy)

    def _density_fluctuation(self, system):
        nx, ny = self.ncoarse
        h, _, _ = np.histogram2d(system.x, system.y, bins=(nx, ny), range=((0, self.Lx), (0, self.Ly)))
        return float(h.std() / h.mean())

    def sample(self, system, m, k):
        m["time"][k] = self.elapsed(system, m)
        m["temperature"][k] = system.kinetic_energy() / system.N
        m["dissipated"][k] = (system.dissipated_energy - float(m["d_start"])) / system.N
        m["density_fluctuation"][k] = self._density_fluctuation(system)

    def finish(self, system, m, blocks):
        t, T, D = m["time"], m["temperature"], m["dissipated"]
        r = float(self.p["r"])
        n = system.N / (self.Lx * self.Ly)
        est = measures.haff_cooling(t, T, D, n, r, blocks)
        T0 = T[0]
        v = {}
        v["t0"] = ((), est["t0"], dict(units="tau", long_name="Haff cooling time t0"))
        v["t0_err"] = ((), est["t0_err"], dict(units="tau", long_name="standard error of t0"))
        v["T0"] = ((), float(T0), dict(units=T_UNIT, long_name="temperature at the start of measurement"))
        add_scalar(v, "I_haff", est["I_haff_blk"], "1", "rescaled heat loss I / ((1 - r) T^1.5) from Haff's law")
        add_scalar(v, "I_direct", est["I_direct_blk"], "1", "rescaled heat loss I / ((1 - r) T^1.5) from the energy dissipated in collisions")
        v["time"] = (("time",), t, dict(units="tau", long_name="time since the start of measurement"))
        v["temperature"] = (("time",), T, dict(units=T_UNIT, long_name="granular temperature"))
        v["dissipated_energy"] = (("time",), D, dict(units="m d^2 / tau^2", long_name="cumulative energy dissipated in collisions per particle"))
        v["density_fluctuation"] = (("time",), m["density_fluctuation"],
                                    dict(units="1", long_name=f"relative std of counts in {self.ncoarse[0]}x{self.ncoarse[1]} coarse cells"))
        v["density_fluctuation_max"] = ((), float(m["density_fluctuation"].max()), dict(units="1", long_name="largest relative density fluctuation over the run"))
        v["density_fluctuation_equilibrium"] = ((), float(m["density_fluctuation"][0]), dict(units="1", long_name="relative density fluctuation of the equilibrated elastic state"))
        attrs = dict(nu=float(self.p["nu"]), T0_setting=float(self.p["T0"]), cooling_fraction=float(1 - T[-1] / T0))
        return v, attrs
