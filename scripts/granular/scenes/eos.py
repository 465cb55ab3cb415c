"""Equation of state (Fig. 1): elastic disks; Z = P / (n T) from the collisional virial.

Default (``boundary="periodic"``): a periodic box built around a strain-free
triangular lattice (``initial.triangular``), so the area fraction is exactly the
requested one, and the pressure comes from the virial theorem,

    P A = N T + W / (2 t),   W = sum over collisions of (r_i - r_j) . dp_i,

accumulated by the kernel (``HardDiskSystem(moments=True)``). There are no
walls, so no wall layers and no collective oscillation of the crystal between
walls: the block means are nearly independent and the error bar is honest
(checked by a blocking analysis in every run and against replicas in the
validation report). In an elastic periodic system the kinetic energy is
conserved, so T is constant and Z = 1 + W / (2 N T t) per block.

``start="square"`` (periodic only, nu < 0.78): the same N in the same box, but on
a square lattice, which hard disks cannot sustain (no shear rigidity): it melts
within a few hundred collisions per particle, so the run approaches its state
from the disordered side while the triangular start approaches it from the
crystal. Where the two agree the run is equilibrated (at 0.70-0.71 they do after
~2500 collisions per particle; docs/validation.md). Where the equilibrium state is
a crystal (nu >= 0.72) the molten square lattice recrystallises with defects that
do not anneal in affordable runs, so it is no check there.

``boundary="walls"``: the same disks between two elastic walls at x = 0 and
x = Lx, periodic in y (the cross-check). The pressure at each wall is the slope
of the momentum given to it against time over the wall length Ly; the walls let
the crystal relax, and P ~ 1/(nu_c - nu) is so steep that a strain of 1e-3 shifts
Z by several per cent, so the bulk area fraction is measured in every sample:
between the particles of x-rank k1*rows + rows/2 and k2*rows + rows/2 (the middles
of lattice layers k1 and k2 in the central half) lie exactly (k2 - k1) * rows
particles; Z = P / (n_bulk T) uses the measured value. The same run also gives the
virial pressure along x, P_xx (Lx - 1) Ly = N T_xx + W_xx / t (the disk centres
span Lx - 1), which must equal the walls' pressure. The walls' block errors are
too large at high density (the crystal's collective oscillation between the walls
anticorrelates the block means); the validation report shows it.
"""
import numpy as np

from ..engine import Boundaries, HardDiskSystem
from ..engine.initial import square_in_box, thermal_velocities, triangular
from .base import ParameterError, Scene, check_area_fraction, check_positive, virial_chunk_Z, virial_probe
from ..estimators import measures
from ..estimators.blocks import blocking_analysis, plateau_test, rate_error, rate_per_block
from .variables import add_scalar

T_UNIT = "m d^2 / tau^2"
BOUNDARIES = ("periodic", "walls")
#: initial positions: the strain-free triangular crystal (approaches a state from the ordered side)
#: or a square lattice in the same box (mechanically unstable: it melts within a few collisions per
#: particle, so the run approaches from the disordered side); two starts that end at the same Z
#: show that the run is equilibrated (docs/validation.md, the melting region)
STARTS = ("triangular", "square")


def bond_order(x, y, Lx, Ly, periodic_x=True):
    """Global bond-orientational order |psi_6| = |mean_j (1/6) sum_k exp(6 i theta_jk)| over the six
    nearest neighbours k of each disk j (periodic in y, and in x if ``periodic_x``).

    1 for a perfect triangular crystal; in a liquid it falls as N^-1/2 (about 0.02 at N = 2000) once
    the orientation decorrelates over the box; a hexatic or a small coexisting box lies between.
    """
    from scipy.spatial import cKDTree

    pts = np.c_[np.mod(x, Lx) if periodic_x else x, np.mod(y, Ly)]
    tree = cKDTree(pts, boxsize=[Lx if periodic_x else 1e12, Ly])
    _, idx = tree.query(pts, k=7)
    d = pts[idx[:, 1:]] - pts[:, None, :]
    d[..., 1] -= Ly * np.round(d[..., 1] / Ly)
    if periodic_x:
        d[..., 0] -= Lx * np.round(d[..., 0] / Lx)
    psi = np.exp(6j * np.arctan2(d[..., 1], d[..., 0])).mean(axis=1)
    return float(abs(psi.mean()))


class EquationOfState(Scene):
    name = "eos"
    defaults = dict(nu=None, r=1.0, aspect=1.0, T0=1.0, boundary="periodic", relax_iterations=0,
                    relax_collisions=40.0, start="triangular")
    #: the virial is accumulated in the kernel (a resumed run must rebuild with it)
    moments = True

    @property
    def lattice_walls(self):
        """The lattice the scene starts from: periodic, or with walls across x."""
        return "periodic" if self.p.get("boundary", "periodic") == "periodic" else "x"

    def validate(self):
        p = self.p
        if p["nu"] is None:
            raise ParameterError("nu: the eos scene needs an area fraction (--nu)")
        check_area_fraction(p["nu"])
        check_positive(p, "aspect")
        check_positive(p, "T0")
        if p["r"] != 1.0:
            raise ParameterError(f"r={p['r']}: the equation-of-state scene is elastic (r = 1)")
        if p["boundary"] not in BOUNDARIES:
            raise ParameterError(f"boundary={p['boundary']!r}: choose one of {', '.join(BOUNDARIES)}")
        if p["start"] not in STARTS:
            raise ParameterError(f"start={p['start']!r}: choose one of {', '.join(STARTS)}")
        if p["start"] != "triangular" and p["boundary"] != "periodic":
            raise ParameterError(f"start={p['start']!r}: only the periodic box has a square-lattice start "
                                 "(with walls the bulk density is read from the crystal's layers; use start=triangular)")
        if p["blocks"] * p["samples"] < 16:
            raise ParameterError(f"samples={p['samples']}: blocks x samples = {p['blocks'] * p['samples']} < 16 "
                                 "(the error analysis needs the counters' increments at several lags)")
        self.periodic = p["boundary"] == "periodic"

    def lay_out(self):
        p = self.p
        if self.periodic:
            self.lay_out_periodic()
            if p["start"] == "square":
                # the same N and box as the crystal (exact nu, a box that fits a strain-free crystal);
                # the vacancies from a stream of their own, so the velocities match the crystal start's
                try:
                    self.start_positions = square_in_box(self.lattice.N, self.Lx, self.Ly,
                                                         np.random.default_rng([p["seed"], 1]))
                except ValueError as e:
                    raise ParameterError(f"start=square: {e}") from None
            return
        self.g = 0.0
        self.lattice = triangular(p["N"], float(p["nu"]), float(p["aspect"]), walls_along="x")
        self.Lx, self.Ly = self.lattice.Lx, self.lattice.Ly
        if self.Ly < 3.0:
            raise ParameterError(f"N={p['N']}: the box is too small for a periodic direction (Ly = {self.Ly:.3g} < 3)")
        self.boundaries = Boundaries(x_low="elastic", x_high="elastic")
        lat = self.lattice
        q = lat.n_layers // 4
        k1, k2 = q, lat.n_layers - 1 - q
        if k2 <= k1:
            raise ParameterError(f"N={p['N']}: too few lattice layers ({lat.n_layers}) between the walls")
        self.ranks = (k1 * lat.n_rows + lat.n_rows // 2, k2 * lat.n_rows + lat.n_rows // 2)

    def _system(self, lattice):
        rng = np.random.default_rng(self.p["seed"])
        v = thermal_velocities(lattice.N, float(self.p["T0"]), rng)
        pos = self.start_positions if self.p["start"] == "square" else lattice.positions
        return HardDiskSystem(pos, v, lattice.Lx, lattice.Ly, self.boundaries,
                              r=1.0, tc=self.p["tc"], seed=self.p["seed"], moments=True)

    def build(self):
        """The crystal (with walls: its wall gaps relaxed so that the bulk is strain-free).

        Periodic: the lattice fills the box exactly and is strain-free by construction.
        Walls: the equilibrium distance of the first layer from a wall is not known
        beforehand; a pilot run measures the bulk layer spacing, and the lattice is
        rebuilt with the wall gap that absorbs the difference (``relax_iterations``
        times; 0 keeps the initial guess). In a fluid the gap does not matter.
        """
        p = self.p
        lat = self.lattice
        nu = float(p["nu"])
        for _ in range(0 if self.periodic else int(p["relax_iterations"])):
            system = self._system(lat)
            nu_meas = []
            chunk = p["relax_collisions"] * system.N / 40
            system.advance_collisions(int(20 * chunk))  # sound crosses the box; the strain settles
            for _ in range(20):
                system.advance_collisions(int(chunk))
                nu_meas.append(self._nu_bulk(system))
            stretch = nu / np.mean(nu_meas)  # measured bulk layer spacing over the lattice's
            h = lat.Ly / lat.n_rows * np.sqrt(3) / 2
            gap = lat.wall_gap - 0.5 * (lat.n_layers - 1) * h * (stretch - 1.0)
            if gap <= 0.5 or nu < 0.70:
                break
            lat = triangular(p["N"], nu, float(p["aspect"]), walls_along="x", wall_gap=gap)
        self.lattice = lat
        self.Lx, self.Ly = lat.Lx, lat.Ly
        return self._system(lat)

    def _nu_bulk(self, system):
        if self.periodic:
            return system.N * (np.pi / 4) / (self.Lx * self.Ly)
        lo, hi = self.ranks
        xs = np.partition(system.x, (lo, hi))
        return (hi - lo) * (np.pi / 4) / ((xs[hi] - xs[lo]) * self.Ly)

    def has_headline(self):
        return self.p.get("boundary", "periodic") == "periodic"

    def headline(self, m, n, blocks):
        r = measures.eos_virial(m["time"], m["virial_xx"], m["virial_yy"], m["temperature"], self.lattice.N,
                                self.Lx * self.Ly, blocks)
        return r["Z"], r["Z_err"]

    def stationarity_probe(self, system):
        return virial_probe(system)

    def stationarity_values(self, before, after):
        return virial_chunk_Z(before, after, self.lattice.N)

    def start_measurement(self, system, n):
        m = dict(time=np.zeros(n + 1), impulse_left=np.zeros(n + 1), impulse_right=np.zeros(n + 1),
                 nu_bulk=np.zeros(n + 1), temperature=np.zeros(n + 1), T_xx=np.zeros(n + 1),
                 virial_xx=np.zeros(n + 1), virial_yy=np.zeros(n + 1))
        return self.first_sample(system, m, impulse0=[system.wall_impulse(0), system.wall_impulse(1)],
                                 virial0=system.virial())

    def sample(self, system, m, k):
        m["time"][k] = self.elapsed(system, m)
        m["impulse_left"][k] = system.wall_impulse(0) - m["impulse0"][0]
        m["impulse_right"][k] = system.wall_impulse(1) - m["impulse0"][1]
        wxx, wyy = system.virial()
        m["virial_xx"][k] = wxx - m["virial0"][0]
        m["virial_yy"][k] = wyy - m["virial0"][1]
        m["nu_bulk"][k] = self._nu_bulk(system)
        m["temperature"][k] = system.temperature()
        m["T_xx"][k] = float(np.mean((system.vx - system.vx.mean()) ** 2))

    def finish(self, system, m, blocks):
        v = {}
        t = m["time"]
        N = system.N
        T_blk = np.array([m["temperature"][a + 1:b + 1].mean() for a, b in blocks])
        Txx_blk = np.array([m["T_xx"][a + 1:b + 1].mean() for a, b in blocks])
        dt = np.array([t[b] - t[a] for a, b in blocks])
        dWxx = np.array([m["virial_xx"][b] - m["virial_xx"][a] for a, b in blocks])
        dWyy = np.array([m["virial_yy"][b] - m["virial_yy"][a] for a, b in blocks])
        add_scalar(v, "temperature", T_blk, T_UNIT, "granular temperature")
        v["time"] = (("time",), t, dict(units="tau", long_name="time since the start of measurement"))
        v["virial_xx"] = (("time",), m["virial_xx"], dict(units="m d^2 / tau", long_name="cumulative collisional virial sum (x_i - x_j) dp_x,i"))
        v["virial_yy"] = (("time",), m["virial_yy"], dict(units="m d^2 / tau", long_name="cumulative collisional virial sum (y_i - y_j) dp_y,i"))
        attrs = dict(nu=float(self.p["nu"]), nu_nominal=N * np.pi / 4 / (self.Lx * self.Ly),
                     aspect=self.Lx / self.Ly, boundary=self.p["boundary"], start=self.p["start"])
        v["psi6"] = ((), bond_order(system.x, system.y, self.Lx, self.Ly, self.periodic),
                     dict(units="1", long_name="global bond-orientational order |psi_6| of the final configuration"))
        if self.periodic:
            self._finish_periodic(v, attrs, m, blocks, N, T_blk, Txx_blk, dt, dWxx, dWyy)
        else:
            self._finish_walls(v, attrs, m, blocks, N, T_blk, Txx_blk, dt, dWxx)
        return v, attrs

    def _finish_periodic(self, v, attrs, m, blocks, N, T_blk, Txx_blk, dt, dWxx, dWyy):
        A = self.Lx * self.Ly
        n = N / A
        nu = N * (np.pi / 4) / A
        est = measures.eos_virial(m["time"], m["virial_xx"], m["virial_yy"], m["temperature"], N, A, blocks)
        P_blk, Z_blk, Z, Z_err, Z_err_blocks = est["P_blk"], est["Z_blk"], est["Z"], est["Z_err"], est["Z_err_blocks"]
        T_mean, two_d, two_s2 = est["T_mean"], est["two_d"], est["two_s2"]
        Pxx_blk = (N * Txx_blk + dWxx / dt) / A
        Pyy_blk = (N * (2 * T_blk - Txx_blk) + dWyy / dt) / A
        add_scalar(v, "pressure", P_blk, "m / tau^2", "pressure from the collisional virial")
        add_scalar(v, "pressure_xx", Pxx_blk, "m / tau^2", "xx component of the pressure tensor (virial)")
        add_scalar(v, "pressure_yy", Pyy_blk, "m / tau^2", "yy component of the pressure tensor (virial)")
        add_scalar(v, "pressure_anisotropy", Pxx_blk / Pyy_blk - 1.0, "1",
                   "P_xx / P_yy - 1 (0 in a strain-free crystal or a fluid)")
        t, W = m["time"], 0.5 * (m["virial_xx"] + m["virial_yy"])
        # blocking analysis on the per-sample series (the block estimate is the mean of its samples:
        # equal sample spacing, constant T in an elastic periodic box)
        z_s = 1.0 + np.diff(W) / np.diff(t) / (N * m["temperature"][1:])
        blk = blocking_analysis(z_s)
        per_block = int(round(len(z_s) / len(blocks)))
        on_plateau, err_plateau = plateau_test(blk, per_block, Z_err_blocks)
        v["temperature_series"] = (("time",), m["temperature"], dict(units=T_UNIT, long_name="granular temperature per sample"))
        v["pressure_err"] = ((), float(Z_err * n * T_mean), dict(units="m / tau^2", long_name="standard error of the pressure (as Z_err)"))
        v["Z_err_blocks"] = ((), float(Z_err_blocks), dict(units="1", long_name="standard error of Z from the block means alone (too large when the vibration dominates)"))
        v["Z"] = ((), float(Z), dict(units="1", long_name="compressibility factor P / (n T) from the collisional virial"))
        v["Z_err"] = ((), float(Z_err), dict(units="1", long_name="standard error of Z (variance of the virial's increments against the lag)"))
        v["nu_bulk"] = ((), float(nu), dict(units="1", long_name="area fraction of the periodic box (exact)"))
        v["nu_bulk_err"] = ((), 0.0, dict(units="1", long_name="standard error of nu_bulk (exact: 0)"))
        v["block_Z"] = (("block",), Z_blk, dict(units="1", long_name="Z per block"))
        v["blocking_size"] = (("blocking_level",), blk["block_size"], dict(units="samples", long_name="block length of the blocking analysis"))
        v["blocking_Z_err"] = (("blocking_level",), blk["err"], dict(units="1", long_name="standard error of Z at this block length"))
        v["blocking_Z_err_err"] = (("blocking_level",), blk["err_err"], dict(units="1", long_name="uncertainty of blocking_Z_err"))
        attrs.update(Z_blocking_plateau=int(on_plateau), Z_err_plateau=float(err_plateau),
                     virial_diffusion=two_d, virial_bounded_variance=two_s2,
                     samples_per_error_block=per_block, pressure_method="collisional virial, periodic box")

    def _finish_walls(self, v, attrs, m, blocks, N, T_blk, Txx_blk, dt, dWxx):
        t = m["time"]
        L = self.Ly
        pl = rate_per_block(t, m["impulse_left"], blocks, per=L)
        pr = rate_per_block(t, m["impulse_right"], blocks, per=L)
        nu_blk = np.array([m["nu_bulk"][a + 1:b + 1].mean() for a, b in blocks])
        Z_blk = 0.5 * (pl + pr) / ((4 * nu_blk / np.pi) * T_blk)
        # virial theorem along x with walls: the centres span Lx - 1
        Pvx_blk = (N * Txx_blk + dWxx / dt) / ((self.Lx - 1.0) * L)
        add_scalar(v, "pressure_left", pl, "m / tau^2", "pressure on the wall at x = 0")
        add_scalar(v, "pressure_right", pr, "m / tau^2", "pressure on the wall at x = Lx")
        add_scalar(v, "pressure", 0.5 * (pl + pr), "m / tau^2", "pressure, mean of the two walls")
        add_scalar(v, "pressure_virial_x", Pvx_blk, "m / tau^2",
                   "pressure along x from the virial, (N T_xx + W_xx / t) / ((Lx - 1) Ly)")
        add_scalar(v, "nu_bulk", nu_blk, "1", "area fraction in the central half between the walls (from x-ranks)")
        Z, Z_err_blocks = add_scalar(v, "Z", Z_blk, "1", "compressibility factor P / (n_bulk T), wall pressure")
        # the block errors of the counters are too large when the crystal's oscillation between the walls
        # dominates (it anticorrelates consecutive blocks): errors from the increments' variance (stats.rate_error)
        errs = {}
        for name, series, scale in (("pressure_left", m["impulse_left"], 1 / L),
                                    ("pressure_right", m["impulse_right"], 1 / L),
                                    ("pressure", 0.5 * (m["impulse_left"] + m["impulse_right"]), 1 / L),
                                    ("pressure_virial_x", m["virial_xx"], 1 / ((self.Lx - 1.0) * L))):
            v[name + "_err_blocks"] = ((), float(v[name + "_err"][1]), dict(units="m / tau^2", long_name=f"block-mean standard error of {name}"))
            errs[name] = rate_error(t, series)[0] * scale
            v[name + "_err"] = ((), float(errs[name]), dict(units="m / tau^2", long_name=f"standard error of {name} (increment variance)"))
        P, nu_b = float(v["pressure"][1]), float(v["nu_bulk"][1])
        Z_err = abs(Z) * np.hypot(errs["pressure"] / P, float(v["nu_bulk_err"][1]) / nu_b)
        v["Z_err_blocks"] = ((), float(Z_err_blocks), dict(units="1", long_name="standard error of Z from the block means alone"))
        v["Z_err"] = ((), float(Z_err), dict(units="1", long_name="standard error of Z (pressure from the increment variance, nu_bulk from blocks)"))
        v["impulse_left"] = (("time",), m["impulse_left"], dict(units="m d / tau", long_name="cumulative momentum given to the wall at x = 0"))
        v["impulse_right"] = (("time",), m["impulse_right"], dict(units="m d / tau", long_name="cumulative momentum given to the wall at x = Lx"))
        v["block_pressure_left"] = (("block",), pl, dict(units="m / tau^2", long_name="pressure on the left wall per block"))
        v["block_pressure_right"] = (("block",), pr, dict(units="m / tau^2", long_name="pressure on the right wall per block"))
        v["block_Z"] = (("block",), Z_blk, dict(units="1", long_name="Z per block"))
        attrs.update(bulk_ranks=list(self.ranks), wall_gap=self.lattice.wall_gap,
                     pressure_method="momentum given to the elastic walls")
