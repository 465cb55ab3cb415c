"""Thermal conductivity and shear viscosity in equilibrium (Fig. 4, second method): elastic disks,
periodic box, no walls.

The engine accumulates the energy's Einstein-Helfand moment G (kinetic transport plus
the energy carried across the contact at every collision, minimum-image separations;
``HardDiskSystem(moments=True)``). The scene samples its kinetic and collisional parts on
both axes at a fixed spacing; kappa is the slope of the mean-squared increment of G in a
lag window given in collision times (``granular.estimators.helfand``: fit MSD = 2 A T^2 kappa
(tau - tau0)), reported as kappa / sqrt(T) to compare with Eq. (5). Total momentum is
zero (``thermal_velocities``), so the energy current is the heat current. No gravity,
no walls, no temperature gradient: what this kappa lacks against the thermal-wall one
is the wall layers and gravity; the box size enters only through the periodic images.

The same run gives the shear viscosity: the engine also accumulates the moments of the two
traceless components of the momentum flux (``HardDiskSystem.shear_parts``), analysed alike with
MSD = 2 A T eta (tau - tau0) in the same lag window, reported as eta / sqrt(T) (the closures'
``shear_viscosity``).
"""
import numpy as np

from ..estimators import helfand as H
from ..engine import HardDiskSystem
from ..engine.initial import thermal_velocities
from .base import ParameterError, Scene, check_area_fraction, check_positive, virial_chunk_Z, virial_probe

T_UNIT = "m d^2 / tau^2"
K_UNIT = "1"  # kappa / sqrt(T): d = m = k_B = 1, the paper's kappa(nu) in units of T^1/2 / d
G_UNIT = "m d^3 / tau^3 * tau"  # energy x length, integrated over time
S_UNIT = "m d^2 / tau"  # momentum x length: the momentum flux's moment


class EquilibriumConduction(Scene):
    name = "helfand"
    defaults = dict(nu=None, r=1.0, aspect=1.0, T0=1.0, lag_min=10, lag_max=50)
    moments = True

    def validate(self):
        p = self.p
        if p["nu"] is None:
            raise ParameterError("nu: the helfand scene needs an area fraction (--nu)")
        check_area_fraction(p["nu"])
        for k in ("aspect", "T0", "lag_min", "lag_max"):
            check_positive(p, k)
        if p["r"] != 1.0:
            raise ParameterError(f"r={p['r']}: the Helfand scene measures equilibrium fluctuations (r = 1)")
        if not float(p["lag_max"]) >= 1.5 * float(p["lag_min"]):
            raise ParameterError(f"lag_max={p['lag_max']}: must be at least 1.5 x lag_min={p['lag_min']} "
                                 "(the fit window needs a range of lags)")
        if float(p["collisions"]) / p["blocks"] <= float(p["lag_max"]):
            raise ParameterError(f"collisions={p['collisions']}: each of the {p['blocks']} blocks must be longer "
                                 f"than the lag window (lag_max = {p['lag_max']} collisions per particle)")
        per_sample = float(p["collisions"]) / (p["blocks"] * p["samples"])  # collisions per particle between samples
        if (float(p["lag_max"]) - float(p["lag_min"])) / per_sample < 3.0:
            raise ParameterError(f"samples={p['samples']}: samples every {per_sample:g} collisions per particle leave "
                                 f"fewer than 3 lags in the window [{p['lag_min']}, {p['lag_max']}]")

    def lay_out(self):
        self.lay_out_periodic()

    def build(self):
        rng = np.random.default_rng(self.p["seed"])
        v = thermal_velocities(self.lattice.N, float(self.p["T0"]), rng)
        return HardDiskSystem(self.lattice.positions, v, self.Lx, self.Ly, self.boundaries,
                              r=1.0, tc=self.p["tc"], seed=self.p["seed"], moments=True)

    def headline(self, m, n, blocks):
        t = m["time"]
        coll = float(m["collisions"][n] - m["collisions"][0])
        if coll <= 0:
            return np.nan, np.nan
        t_coll = t[n] * self.lattice.N / coll
        a = H.analyse(m["kinetic"][:n + 1], m["collisional"][:n + 1], float(t[1] - t[0]), self.Lx * self.Ly,
                      float(m["temperature"][:n + 1].mean()), t_coll, float(self.p["lag_min"]),
                      float(self.p["lag_max"]), blocks=len(blocks))
        return a["kappa_total"], a["kappa_total_err"]

    def stationarity_probe(self, system):
        return virial_probe(system)

    def stationarity_values(self, before, after):
        return virial_chunk_Z(before, after, self.lattice.N)

    def start_measurement(self, system, n):
        m = dict(time=np.zeros(n + 1), temperature=np.zeros(n + 1), kinetic=np.zeros((n + 1, 2)),
                 collisional=np.zeros((n + 1, 2)), shear_kinetic=np.zeros((n + 1, 2)),
                 shear_collisional=np.zeros((n + 1, 2)), collisions=np.zeros(n + 1))
        return self.first_sample(system, m, c_start=float(system.pair_collisions))

    def sample(self, system, m, k):
        kx, ky, cx, cy = system.helfand_parts()
        m["time"][k] = self.elapsed(system, m)
        m["temperature"][k] = system.temperature()
        m["kinetic"][k] = kx, ky
        m["collisional"][k] = cx, cy
        sk_xy, sk_d, sc_xy, sc_d = system.shear_parts()
        m["shear_kinetic"][k] = sk_xy, sk_d
        m["shear_collisional"][k] = sc_xy, sc_d
        m["collisions"][k] = system.pair_collisions

    def finish(self, system, m, blocks):
        p = self.p
        t = m["time"]
        dt = float(t[1] - t[0])
        collisions = system.pair_collisions - float(m["c_start"])
        if collisions <= 0:
            raise RuntimeError("no collisions during the measurement: kappa is undefined")
        t_coll = t[-1] * system.N / collisions  # time per collision per particle (pair collisions / N)
        T = float(m["temperature"].mean())
        area = self.Lx * self.Ly
        a = H.analyse(m["kinetic"], m["collisional"], dt, area, T, t_coll, float(p["lag_min"]),
                      float(p["lag_max"]), blocks=len(blocks))
        v = _coefficient_variables(a, "kappa", "thermal conductivity kappa / sqrt(T)", len(blocks))
        visc = H.analyse(m["shear_kinetic"], m["shear_collisional"], dt, area, T, t_coll, float(p["lag_min"]),
                         float(p["lag_max"]), blocks=len(blocks), coefficient="eta")
        v.update(_coefficient_variables(visc, "eta", "shear viscosity eta / sqrt(T)", len(blocks)))
        v["lag"] = (("lag",), a["tau"], dict(units="tau", long_name="lag"))
        v["lag_mid"] = (("lag_mid",), a["tau_mid"], dict(units="tau", long_name="geometric midpoint of two lags"))
        T_blk = np.array([m["temperature"][s + 1:e + 1].mean() for s, e in blocks])
        v["temperature"] = ((), T, dict(units=T_UNIT, long_name="temperature (kinetic energy per particle)"))
        v["temperature_err"] = ((), float(T_blk.std(ddof=1) / np.sqrt(len(T_blk))),
                                dict(units=T_UNIT, long_name="standard error of the temperature"))
        v["time"] = (("time",), t, dict(units="tau", long_name="time since the start of measurement"))
        v["helfand_kinetic"] = (("time", "axis"), m["kinetic"], dict(
            units=G_UNIT, long_name="kinetic part of the energy's Helfand moment (x, y) since the start of the run"))
        v["helfand_collisional"] = (("time", "axis"), m["collisional"], dict(
            units=G_UNIT, long_name="collisional part of the energy's Helfand moment (x, y) since the start of the run"))
        for part in ("kinetic", "collisional"):
            v[f"shear_{part}"] = (("time", "axis"), m[f"shear_{part}"], dict(
                units=S_UNIT, long_name=f"{part} part of the momentum flux's Helfand moments (xy, (xx - yy)/2) "
                                        "since the start of the run"))
        lo, hi = a["lag_window"]
        v["t_collision"] = ((), t_coll, dict(units="tau", long_name="collision time: time per pair collision per particle (N / rate)"))
        attrs = dict(nu=float(p["nu"]), nu_nominal=system.N * np.pi / 4 / area, t_collision=t_coll,
                     lag_min_collisions=float(p["lag_min"]), lag_max_collisions=float(p["lag_max"]),
                     lag_window_tau=f"{lo * dt:.6g} {hi * dt:.6g}",
                     estimator="fit of MSD(tau) = 2 A T^2 kappa (tau - tau0) over the lag window, both axes, "
                               "all time origins; kappa reported / sqrt(T); eta likewise from MSD = 2 A T eta "
                               "(tau - tau0) of the xy and (xx - yy)/2 momentum-flux moments")
        return v, attrs


#: the long names of the parts of a Helfand coefficient (``estimators.helfand.PARTS``)
_PART_NAMES = {"total": "{what} (Einstein-Helfand, lag-window fit)", "kinetic": "kinetic part of {what}",
               "collisional": "collisional-transfer part of {what}", "cross": "kinetic-collisional cross part of {what}"}


def _coefficient_variables(a, name, what, n_blocks):
    """The run file's variables of one coefficient (``name`` = kappa or eta) from ``estimators.helfand.analyse``."""
    v = {}
    for part in H.PARTS:
        desc = _PART_NAMES[part].format(what=what)
        key = name if part == "total" else f"{name}_{part}"
        v[key] = ((), a[f"{name}_{part}"], dict(units=K_UNIT, long_name=desc))
        v[key + "_err"] = ((), a[f"{name}_{part}_err"],
                           dict(units=K_UNIT, long_name=f"standard error of {desc}, from {n_blocks} blocks"))
        v[f"block_{key}"] = (("block",), a[f"{name}_{part}_block"], dict(units=K_UNIT, long_name=f"{desc}, per block"))
        prefix = "" if name == "kappa" else f"{name}_"
        v[f"{prefix}growth_{part}"] = ((), a[f"growth_{part}"], dict(
            units=K_UNIT, long_name=f"d {name}_slope / d ln tau of the {part} part in the lag window (2D tail: > 0)"))
        v[f"{prefix}tau0_{part}"] = ((), a[f"tau0_{part}"], dict(
            units="tau", long_name=f"lag offset of the {part} part's MSD line for {name} (correlation time of its increments)"))
        v[f"{name}_msd_{part}"] = (("lag",), a[f"{name}_msd_{part}"], dict(
            units=K_UNIT, long_name=f"MSD(tau) / (norm tau) of the {part} part of {name}"))
        v[f"{name}_slope_{part}"] = (("lag_mid",), a[f"{name}_slope_{part}"], dict(
            units=K_UNIT, long_name=f"local slope dMSD/dtau / norm of the {part} part of {name} "
                                    "(running Green-Kubo integral)"))
    return v
