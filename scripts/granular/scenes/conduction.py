"""Heat conduction at uniform density (Figs. 3-4).

Periodic in x; thermal walls at y = 0 (hot, T_hot) and y = Ly (cold, T_cold);
gravity -g y. The hot wall is at the bottom: with uniform n, hydrostatics
dP/dy = -m n g needs P, hence T, to fall upwards (the paper's text has the walls
the other way round, which cannot give a uniform density; docs/conventions.md). Unless
given, g follows the paper's rule, hydrostatic balance for a linear T profile at
uniform density: g = Z(nu) (T_hot - T_cold) / (m H), H = Ly.

The scene records the raw data per block (T^1.5 profile, each wall's heat flux, the
bulk area fraction); kappa at each wall is ``granular.estimators.wallfit.wall_kappa`` on
them (the one estimator Figs. 3-4, the tables and the validation report use too), at the
run's ``fit_window`` and ``fit_skip``.
"""
import numpy as np

from .. import closures
from ..leidenfrost_parameters import gravity_parameter, heat_loss_parameter
from ..engine import Boundaries, HardDiskSystem
from ..engine.initial import triangular
from ..estimators import measures, wallfit
from ..estimators.blocks import block_mean
from ..estimators.profiles import nan_block_mean
from ..estimators.linefit import line
from . import profiles
from .base import ParameterError, Scene, check_area_fraction, check_positive
from .variables import add_scalar


def gravity_rule(nu, T_hot, T_cold, H):
    """g = Z(nu) (T_hot - T_cold) / H: uniform density under a linear temperature profile."""
    return float(closures.Z(nu)) * (T_hot - T_cold) / H


#: the fewest bins in a wall's fit window (a line and its error; ``estimators.linefit``)
MIN_FIT_BINS = 3
#: Gaussian width (d) that averages out the crystal's layering in the density profile
SMOOTH_SIGMA = 2.0


class HeatConduction(Scene):
    name = "conduction"
    lattice_walls = "y"
    fine_bins_per_d = 1.0 / profiles.FINE_BIN
    defaults = dict(nu=None, r=0.99999, g=None, T_hot=3.0, T_cold=1.0, aspect=1.0,
                    fit_window=wallfit.FIT_WINDOW, fit_skip=wallfit.FIT_SKIP, bin_width=1.0, resample_tangential=False)

    def validate(self):
        p = self.p
        if p["nu"] is None:
            raise ParameterError("nu: the conduction scene needs an area fraction (--nu)")
        check_area_fraction(p["nu"])
        for k in ("T_hot", "T_cold", "aspect", "fit_window", "bin_width"):
            check_positive(p, k)
        check_positive(p, "fit_skip", allow_zero=True)
        if p["T_hot"] <= p["T_cold"]:
            raise ParameterError(f"T_hot={p['T_hot']}: the bottom wall must be hotter than the top (T_cold={p['T_cold']})")
        if not 0 < p["fit_window"] <= 0.5:
            raise ParameterError(f"fit_window={p['fit_window']}: a fraction of the height in (0, 0.5]")
        if p["g"] is not None:
            check_positive(p, "g", allow_zero=True)

    def lay_out(self):
        p = self.p
        self.lattice = triangular(p["N"], float(p["nu"]), float(p["aspect"]), walls_along="y")
        self.Lx, self.Ly = self.lattice.Lx, self.lattice.Ly
        if self.Lx < 3.0:
            raise ParameterError(f"N={p['N']}: the box is narrower than 3 diameters")
        if p["g"] is None:
            self.g = gravity_rule(float(p["nu"]), p["T_hot"], p["T_cold"], self.Ly)
            self.g_from_rule = True
        else:
            self.g = float(p["g"])
            self.g_from_rule = False
        self.boundaries = Boundaries(y_low="thermal", y_high="thermal", T_y_low=float(p["T_hot"]),
                                     T_y_high=float(p["T_cold"]),
                                     resample_tangential=bool(p["resample_tangential"]))
        nb = p["bins"] or max(8, int(round(self.Ly / p["bin_width"])))
        self.edges = np.linspace(0.0, self.Ly, nb + 1)
        self.fine_edges = profiles.fine_edges(self.Ly)
        if 2 * p["fit_skip"] + 2 * p["fit_window"] * self.Ly > self.Ly:
            room = (f"needs a height above {2 * p['fit_skip'] / (1 - 2 * p['fit_window']):.3g}: raise N or the aspect "
                    "ratio" if p["fit_window"] < 0.5 else "leaves no room for fit_skip > 0")
            raise ParameterError(f"fit_skip={p['fit_skip']}: the wall fit windows overlap in a box of height {self.Ly:.3g} "
                                 f"(N={p['N']}, aspect={p['aspect']}; fit_window={p['fit_window']} {room})")
        self._check_fit_bins()

    def _check_fit_bins(self):
        """Each wall's T^1.5 line needs at least MIN_FIT_BINS bins in its window: refuse bins so wide
        (``bins``, ``bin_width``) that the run's kappa could not be fitted at its end."""
        p = self.p
        y = 0.5 * (self.edges[1:] + self.edges[:-1])
        width = self.edges[1] - self.edges[0]
        window = p["fit_window"] * self.Ly
        counts = [int(wallfit.wall_window(y, self.Ly, wall, p["fit_window"], p["fit_skip"]).sum())
                  for wall in ("bottom", "top")]
        if min(counts) >= MIN_FIT_BINS:
            return
        name = f"bins={p['bins']}" if p["bins"] else f"bin_width={p['bin_width']:g}"
        raise ParameterError(
            f"{name}: bins {width:.3g} d wide put {min(counts)} bin(s) in a wall's fit window ({window:.3g} d: "
            f"fit_window={p['fit_window']:g} of H = {self.Ly:.3g} beyond fit_skip={p['fit_skip']:g} d), and the "
            f"wall fit of kappa needs {MIN_FIT_BINS}; use --bin-width <= {window / MIN_FIT_BINS:.3g} (without "
            "--bins) or a wider --fit-window")

    def build(self):
        p = self.p
        rng = np.random.default_rng(p["seed"])
        pos = self.lattice.positions
        # start from the expected steady state: T^1.5 linear between the walls
        s = pos[:, 1] / self.Ly
        T = ((1 - s) * p["T_hot"] ** 1.5 + s * p["T_cold"] ** 1.5) ** (2.0 / 3.0)
        v = rng.normal(size=pos.shape) * np.sqrt(T)[:, None]
        v -= v.mean(axis=0)
        return HardDiskSystem(pos, v, self.Lx, self.Ly, self.boundaries, g=self.g, r=float(p["r"]),
                              tc=p["tc"], seed=p["seed"])

    def headline(self, m, n, blocks):
        y = 0.5 * (self.edges[1:] + self.edges[:-1])
        bin_area = (self.edges[1] - self.edges[0]) * self.Lx
        r = measures.conduction_kappa(y, {f: m[f] for f in profiles.FIELDS}, m["time"], m["energy_bottom"],
                                      m["energy_top"], blocks, self.Ly, self.Lx, bin_area, float(self.p["r"]),
                                      float(self.p["nu"]), self.p["fit_window"], self.p["fit_skip"])
        return r["kappa"], r["kappa_err"]

    def stationarity_probe(self, system):
        return dict(t=float(system.time), bottom=float(system.wall_energy(2)), top=float(system.wall_energy(3)),
                    lost=float(system.dissipated_energy))

    def stationarity_values(self, before, after):
        """Each wall's heat flux per unit length over the chunk, and the energy balance: what the walls
        gave minus what collisions dissipated, over the bottom wall's input (0 in a steady state)."""
        dt = (after["t"] - before["t"]) * self.Lx
        qb, qt = (after["bottom"] - before["bottom"]) / dt, (after["top"] - before["top"]) / dt
        loss = (after["lost"] - before["lost"]) / dt
        return {"flux_bottom": qb, "flux_top": qt, "balance": (qb + qt - loss) / qb if qb else np.nan}

    def stationarity_ready(self, values):
        """Both walls' fluxes balance the bulk loss within their errors (last half of the chunks)."""
        from ..estimators.precision import PrecisionError, balance_test

        b = values.get("balance", [])
        try:
            return balance_test(b[len(b) // 2:])["balanced"]
        except PrecisionError:
            return False

    def start_measurement(self, system, n):
        m = profiles.allocate(n, len(self.edges) - 1)
        m.update(time=np.zeros(n + 1), energy_bottom=np.zeros(n + 1), energy_top=np.zeros(n + 1),
                 fine_count=np.zeros((n + 1, len(self.fine_edges) - 1), dtype=np.float32))
        return self.first_sample(system, m, e_start=[system.wall_energy(2), system.wall_energy(3)])

    def sample(self, system, m, k):
        m["time"][k] = self.elapsed(system, m)
        m["energy_bottom"][k] = system.wall_energy(2) - m["e_start"][0]
        m["energy_top"][k] = system.wall_energy(3) - m["e_start"][1]
        profiles.record(m, k, system.y, system.vx, system.vy, self.edges)
        profiles.record_counts(m["fine_count"][k], system.y, self.fine_edges)

    def _smooth_densities(self, m, blocks):
        """Per block: area fraction in the two fit windows and the bulk (smooth windows), the
        smoothed density profile n(y) (Gaussian, sigma = SMOOTH_SIGMA) on the fine grid."""
        p, H, L = self.p, self.Ly, self.Lx
        fe = self.fine_edges
        dy = fe[1] - fe[0]
        yc = 0.5 * (fe[1:] + fe[:-1])
        w, s = p["fit_window"] * H, p["fit_skip"]
        nu_b, nu_t, nu_bulk, smooth = [], [], [], []
        for a, b in blocks:
            n_f = m["fine_count"][a + 1:b + 1].sum(axis=0, dtype=float) / ((b - a) * L * dy)
            nu_b.append(np.pi / 4 * profiles.hann_window_mean(yc, n_f, s, s + w))
            nu_t.append(np.pi / 4 * profiles.hann_window_mean(yc, n_f, H - s - w, H - s))
            nu_bulk.append(np.pi / 4 * profiles.hann_window_mean(yc, n_f, s, H - s))
            smooth.append(profiles.gaussian_smooth(n_f, dy, SMOOTH_SIGMA))
        interior = (yc >= s + 3 * SMOOTH_SIGMA) & (yc <= H - s - 3 * SMOOTH_SIGMA)
        return np.array(nu_b), np.array(nu_t), np.array(nu_bulk), np.array(smooth), yc, interior

    def finish(self, system, m, blocks):
        p = self.p
        t = m["time"]
        H, L = self.Ly, self.Lx
        bin_area = (self.edges[1] - self.edges[0]) * L
        y = 0.5 * (self.edges[1:] + self.edges[:-1])
        nu_b_blk, nu_t_blk, nu_bulk_blk, smooth_blk, y_fine, interior = self._smooth_densities(m, blocks)
        kap = measures.conduction_kappa(y, {f: m[f] for f in profiles.FIELDS}, t, m["energy_bottom"], m["energy_top"],
                                        blocks, H, L, bin_area, float(p["r"]), float(nu_bulk_blk.mean()),
                                        p["fit_window"], p["fit_skip"])
        qb, qt, n_blk, T_blk, T15_blk = (kap[k] for k in ("flux_bottom_blk", "flux_top_blk", "n_blk", "T_blk", "T15_blk"))
        T15, T15_err = nan_block_mean(T15_blk)
        n_mean, _ = block_mean(n_blk)
        fit_b = (kap["intercept_bottom"], kap["slope_bottom"])
        fit_t = (kap["intercept_top"], kap["slope_top"])
        # the linear trend of n(y) misses the U shape that constant g and a linear T^1.5 give
        bulk = (y >= p["fit_skip"]) & (y <= H - p["fit_skip"])
        a0, b0 = line(y[bulk], n_mean[bulk])
        n_bulk = n_mean[bulk].mean()
        smooth = smooth_blk.mean(axis=0)
        inner = smooth[interior]
        contrast = float((inner.max() - inner.min()) / inner.mean()) if inner.size else np.nan
        contrast_blk = np.array([(sb[interior].max() - sb[interior].min()) / sb[interior].mean() if inner.size else np.nan
                                 for sb in smooth_blk])
        jump_b = p["T_hot"] - max(fit_b[0], 0.0) ** (2 / 3)
        jump_t = p["T_cold"] - max(fit_t[0] + fit_t[1] * H, 0.0) ** (2 / 3)

        v = profiles.profile_vars(self.edges, n_blk, T_blk)
        v["T15"] = (("y",), T15, dict(units="(m d^2 / tau^2)^1.5", long_name="T^1.5"))
        v["T15_err"] = (("y",), T15_err, dict(units="(m d^2 / tau^2)^1.5", long_name="standard error of T^1.5"))

        add_scalar(v, "heat_flux_bottom", qb, "m / tau^3", "energy per unit time and wall length given to the gas by the bottom (hot) wall")
        add_scalar(v, "heat_flux_top", qt, "m / tau^3", "energy per unit time and wall length given to the gas by the top (cold) wall")
        for name, what in (("kappa_bottom", "thermal conductivity coefficient kappa(nu) (flux = kappa T^1/2 dT/dy) at the bottom wall"),
                           ("kappa_top", "thermal conductivity coefficient kappa(nu) at the top wall"),
                           ("kappa", "thermal conductivity coefficient, mean of the two walls")):
            v[name] = ((), float(kap[name]), dict(units="1", long_name=what + " (wallfit.wall_kappa)"))
            v[name + "_err"] = ((), float(kap[name + "_err"]), dict(units="1", long_name="jackknife standard error of " + what))
        # raw per-block data: the analysis's kappa estimator (wallfit.wall_kappa) refits any window
        # and gets its errors from these blocks
        v["block_T15"] = (("block", "y"), T15_blk, dict(units="(m d^2 / tau^2)^1.5", long_name="T^1.5 per block"))
        v["block_n"] = (("block", "y"), n_blk, dict(units="d^-2", long_name="number density per block"))
        v["block_heat_flux_bottom"] = (("block",), qb, dict(units="m / tau^3", long_name="bottom wall's heat flux per block"))
        v["block_heat_flux_top"] = (("block",), qt, dict(units="m / tau^3", long_name="top wall's heat flux per block"))
        v["block_nu_bulk"] = (("block",), nu_bulk_blk, dict(units="1", long_name="bulk area fraction per block"))
        add_scalar(v, "nu_bulk", nu_bulk_blk, "1", "area fraction between the skipped wall layers (sin^2 window)")
        add_scalar(v, "nu_fit_bottom", nu_b_blk, "1", "area fraction in the bottom fit window (sin^2 window)")
        add_scalar(v, "nu_fit_top", nu_t_blk, "1", "area fraction in the top fit window (sin^2 window)")
        v["density_contrast"] = ((), contrast, dict(
            units="1", long_name=f"(max - min) / mean of the time-averaged n(y) smoothed over {SMOOTH_SIGMA:g} d, "
                                 "between the skipped wall layers"))
        v["density_contrast_err"] = ((), float(np.nanstd(contrast_blk, ddof=1) / np.sqrt(len(contrast_blk))), dict(
            units="1", long_name="block scatter of the density contrast (per-block profiles are noisier: an upper bound)"))
        v["n_smooth"] = (("y",), np.interp(y, y_fine, smooth), dict(
            units="d^-2", long_name=f"number density smoothed with a Gaussian of {SMOOTH_SIGMA:g} d (layering removed)"))
        v["T_jump_bottom"] = ((), float(jump_b), dict(units="m d^2 / tau^2", long_name="T_hot minus the gas temperature extrapolated to y = 0"))
        v["T_jump_top"] = ((), float(jump_t), dict(units="m d^2 / tau^2", long_name="T_cold minus the gas temperature extrapolated to y = H"))
        v["fit_bottom"] = (("coef",), np.array(fit_b), dict(units="T^1.5, T^1.5/d", long_name="intercept and slope of the T^1.5 fit at the bottom wall"))
        v["fit_top"] = (("coef",), np.array(fit_t), dict(units="T^1.5, T^1.5/d", long_name="intercept and slope of the T^1.5 fit at the top wall"))
        v["time"] = (("time",), t, dict(units="tau", long_name="time since the start of measurement"))
        v["energy_bottom"] = (("time",), m["energy_bottom"], dict(units="m d^2 / tau^2", long_name="cumulative energy given to the gas by the bottom wall"))
        # per-sample profile sums: the estimator refits any prefix of the run (error against run time)
        for f in profiles.FIELDS:
            v[f"sample_{f}"] = (("time", "y"), m[f].astype(np.float64), dict(
                units="1" if f == "count" else "d / tau" if f != "sum_v2" else "d^2 / tau^2",
                long_name=f"{f.replace('_', ' of ')} of the disks in each bin at each sample"))
        v["energy_top"] = (("time",), m["energy_top"], dict(units="m d^2 / tau^2", long_name="cumulative energy given to the gas by the top wall"))
        attrs = dict(nu=float(p["nu"]), nu_nominal=system.N * np.pi / 4 / (L * H), H=H, L=L,
                     g_from_rule=int(self.g_from_rule), T_hot=float(p["T_hot"]), T_cold=float(p["T_cold"]),
                     fit_window=float(p["fit_window"]), fit_skip=float(p["fit_skip"]),
                     R=heat_loss_parameter(float(p["r"]), H), F=gravity_parameter(self.g, H, float(p["T_hot"])),
                     density_contrast_linear=float(abs(b0) * (H - 2 * p["fit_skip"]) / n_bulk))
        return v, attrs
