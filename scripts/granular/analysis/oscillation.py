"""The levitating cluster's oscillation: spectrum of the centre-of-mass height, and what it
does to the time-averaged profiles.

In MD the centre of mass of a Leidenfrost state moves up and down by a few diameters
while the static hydrodynamics has none of it. Two measurements:

* the power spectrum of the centre-of-mass height (Welch: the measurement cut into
  segments, Hann window, periodograms averaged), fitted by the spectrum of a
  noise-driven damped oscillator, S(f) = 4 gamma w0^2 sigma^2 / ((w0^2 - w^2)^2 + gamma^2 w^2)
  with w = 2 pi f: its frequency f0 = w0 / 2 pi, damping rate gamma (quality factor
  Q = w0 / gamma) and rms amplitude sigma; errors by the jackknife over segments. A
  resonance (Q > 1/2) distinguishes an oscillation from a random drift, and the kurtosis of
  the excursions a noise-driven decaying mode (3, Gaussian) from a limit cycle (1.5, a sine).
* the top of the cluster in the laboratory frame and in the frame moving with the centre
  of mass: each profile's top fitted by a step smeared by a Gaussian of width w (bin
  averages of n_in erfc((y - y_top)/(sqrt 2 w))/2 + n_out), per block for the error. A
  time-average over a displacement of variance s^2 adds s^2 to w^2, so
  (w_lab^2 - w_co^2) / w_lab^2 is the part of the top's width the oscillation explains.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares
from scipy.special import digamma, erfc

from ..estimators.blocks import block_mean, jackknife_error
from ..closures import NU_C

#: the segments of a centre-of-mass series whose spectra are averaged (the config's
#: ``leidenfrost.oscillation_segments``, ``--segments`` of the scripts that draw or tabulate it)
SEGMENTS = 6


# ----------------------------------------------------------------------------- spectrum
def segment_periodograms(t, x, n_segments):
    """One-sided periodograms (Hann window, mean removed) of ``n_segments`` equal consecutive segments.

    ``t`` must be uniform. Returns (f, P) with P of shape (n_segments, n_freq), frequencies
    in cycles per unit of t, normalised so that sum(P[k]) df is the segment's variance.
    The zero frequency is left out.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if n_segments < 2:
        raise ValueError(f"n_segments={n_segments}: need at least 2 for an error")
    dt = float(np.median(np.diff(t)))
    if not dt > 0 or np.max(np.abs(np.diff(t) - dt)) > 1e-6 * dt:
        raise ValueError("the time series must be uniformly sampled")
    M = len(x) // n_segments
    if M < 8:
        raise ValueError(f"{len(x)} samples are too few for {n_segments} segments")
    w = np.hanning(M)
    f = np.fft.rfftfreq(M, dt)[1:]
    P = []
    for k in range(n_segments):
        s = x[k * M:(k + 1) * M]
        s = (s - s.mean()) * w
        P.append(2.0 * dt * np.abs(np.fft.rfft(s)[1:]) ** 2 / np.sum(w * w))
    P = np.array(P)
    if M % 2 == 0:
        P[:, -1] *= 0.5  # the Nyquist bin appears once in a one-sided spectrum
    return f, P


def dho_spectrum(f, sigma2, f0, gamma):
    """One-sided power spectrum of a noise-driven damped oscillator x'' + gamma x' + w0^2 x = noise
    with variance sigma2 (integral over f >= 0 = sigma2)."""
    w = 2.0 * np.pi * np.asarray(f, float)
    w0 = 2.0 * np.pi * f0
    return 4.0 * gamma * w0 ** 2 * sigma2 / ((w0 ** 2 - w ** 2) ** 2 + (gamma * w) ** 2)


def fit_dho(f, S, n_avg, f_max_factor=10.0):
    """Least-squares fit of ln S by ln dho_spectrum over frequencies up to f_max_factor times the
    first guess of f0, each decade weighted alike (the periodogram's bins are uniform in f).

    First guesses from the spectrum's moments: for the damped oscillator <x'^2> = w0^2 <x^2>, so
    w0^2 = integral w^2 S / integral S; damping gamma = w0 (Q = 1). ``n_avg`` periodograms were
    averaged into S: E ln S = ln S_true + digamma(n) - ln n (the chi^2_{2n}/2n law of an averaged
    periodogram), corrected here so that sigma2 is not biased low. Returns dict(sigma2, f0, gamma).
    """
    f = np.asarray(f, float)
    S = np.asarray(S, float)
    df = f[1] - f[0] if len(f) > 1 else f[0]
    var = float(np.sum(S) * df)
    f0g = math.sqrt(float(np.sum(f * f * S) / np.sum(S)))
    sel = (f <= f_max_factor * f0g) & (S > 0)
    if sel.sum() < 4:
        sel = S > 0
    fs, lS = f[sel], np.log(S[sel]) - (digamma(n_avg) - math.log(n_avg))
    w = np.sqrt(df / fs)  # equal weight per decade
    p0 = np.log([max(var, 1e-300), f0g, 2.0 * np.pi * f0g])

    def res(q):
        return w * (np.log(dho_spectrum(fs, *np.exp(q))) - lS)

    # bounds keep a spectrum that is not an oscillator's (a line, a drift) from running away
    lo = np.log([var * 1e-3, f[0] / 10, 2 * np.pi * f[0] / 1e3])
    hi = np.log([var * 1e3, f[-1], 2 * np.pi * f[-1] * 10])
    sol = least_squares(res, np.clip(p0, lo + 1e-9, hi - 1e-9), bounds=(lo, hi), method="trf")
    s2, f0, g = np.exp(sol.x)
    return {"sigma2": float(s2), "f0": float(f0), "gamma": float(g)}


def oscillation_summary(t, x, n_segments=SEGMENTS, v=None):
    """Frequency, damping and amplitude of the centre-of-mass oscillation with jackknife errors.

    Returns dict: f0 (resonance frequency, cycles per unit time), period = 1/f0, gamma (damping
    rate), Q = 2 pi f0 / gamma, amplitude (rms of the fitted oscillator, sqrt sigma2), rms (the
    series' own standard deviation), f_peak (the frequency of the averaged spectrum's maximum),
    each with ``_err`` (jackknife over the segments; rms: block error of the segments' std),
    and the spectrum itself (f, S, S_err, S_fit) for plotting. With the velocity ``v`` = dx/dt also
    ``f_moment`` = sqrt(<v^2>/<x^2>) / 2 pi, the oscillator's frequency without a fit (an upper
    bound when v carries noise faster than the oscillation, as the disks' thermal motion does).
    """
    x = np.asarray(x, float)
    v = None if v is None else np.asarray(v, float)
    f, P = segment_periodograms(t, x, n_segments)
    K = len(P)
    S = P.mean(axis=0)
    full = fit_dho(f, S, K)
    jk = []
    for i in range(K):
        Si = np.delete(P, i, axis=0).mean(axis=0)
        jk.append(fit_dho(f, Si, K - 1))

    def derived(d):
        return dict(f0=d["f0"], period=1.0 / d["f0"], gamma=d["gamma"], Q=2 * np.pi * d["f0"] / d["gamma"],
                    amplitude=math.sqrt(d["sigma2"]))

    out = derived(full)
    # a resonance worth the name: underdamped (Q > 1/2) and inside the resolved band, not at its edge
    out["resonance"] = bool(out["Q"] > 0.5 and f[0] < out["f0"] < 0.5 * f[-1])
    jd = [derived(d) for d in jk]
    for key in [k for k in out if k != "resonance"]:
        vals = np.array([d[key] for d in jd])
        out[key + "_err"] = jackknife_error(vals)
    M = len(x) // K
    seg_std = np.array([np.std(np.asarray(x[i * M:(i + 1) * M], float)) for i in range(K)])
    out["rms"], out["rms_err"] = (float(v) for v in block_mean(seg_std))
    # a noise-driven linear oscillator has Gaussian excursions (kurtosis 3); a limit cycle (a
    # saturated instability) has the arcsine law of a sine, kurtosis 1.5
    def kurt(idx):
        xs = np.concatenate([x[i * M:(i + 1) * M] - np.mean(x[i * M:(i + 1) * M]) for i in idx])
        return float(np.mean(xs ** 4) / np.mean(xs ** 2) ** 2)
    out["kurtosis"] = kurt(range(K))
    jk_k = np.array([kurt([j for j in range(K) if j != i]) for i in range(K)])
    out["kurtosis_err"] = jackknife_error(jk_k)
    if v is not None:
        # model-free check: a noise-driven oscillator has <x'^2> = w0^2 <x^2> (v = x', the measured velocity)
        def f_moment(idx):
            xs = np.concatenate([x[i * M:(i + 1) * M] - np.mean(x[i * M:(i + 1) * M]) for i in idx])
            vs = np.concatenate([v[i * M:(i + 1) * M] - np.mean(v[i * M:(i + 1) * M]) for i in idx])
            return math.sqrt(np.mean(vs * vs) / np.mean(xs * xs)) / (2 * np.pi)
        out["f_moment"] = f_moment(range(K))
        jv = np.array([f_moment([j for j in range(K) if j != i]) for i in range(K)])
        out["f_moment_err"] = jackknife_error(jv)
    kp = int(np.argmax(S))
    out["f_peak"] = float(f[kp])
    out["f_peak_err"] = float(f[1] - f[0]) / 2 if len(f) > 1 else math.nan
    out.update(f=f, S=S, S_err=P.std(axis=0, ddof=1) / math.sqrt(K), S_fit=dho_spectrum(f, full["sigma2"], full["f0"],
                                                                                      full["gamma"]))
    out["segments"] = K
    return out


# ----------------------------------------------------------------------------- the cluster's top
def _step_bin_means(edges, n_in, n_out, y_top, w):
    """Bin averages of n_out + n_in erfc((y - y_top)/(sqrt 2 w)) / 2 over the bins ``edges``."""
    s = math.sqrt(2.0) * w
    u = (np.asarray(edges, float) - y_top) / s
    # antiderivative of erfc: u erfc(u) - exp(-u^2)/sqrt(pi)
    A = u * erfc(u) - np.exp(-u * u) / math.sqrt(math.pi)
    return n_out + 0.5 * n_in * s * np.diff(A) / np.diff(edges)


def fit_top(edges, n, y_peak, window=None):
    """Height y_top and width w of the cluster's top: a Gaussian-smeared step fitted to the bins
    from the density peak ``y_peak`` up to ``window`` above it (default: to the lid).

    Returns dict(y_top, w, n_in, n_out); NaNs when the profile has no top (no fall to half the
    peak above it) or the fit fails.
    """
    edges = np.asarray(edges, float)
    n = np.asarray(n, float)
    c = 0.5 * (edges[1:] + edges[:-1])
    hi = edges[-1] if window is None else y_peak + window
    sel = np.isfinite(n) & (c >= y_peak) & (c <= hi)
    bad = dict(y_top=math.nan, w=math.nan, n_in=math.nan, n_out=math.nan)
    if sel.sum() < 5:
        return bad
    cs, ns = c[sel], n[sel]
    npk = float(ns[0])
    below = np.nonzero(ns < 0.5 * npk)[0]
    if not below.size or npk <= 0:
        return bad
    y_half = float(cs[below[0]])
    dy = float(edges[1] - edges[0])
    idx = np.nonzero(sel)[0]
    e = edges[idx[0]:idx[-1] + 2]

    def res(q):
        n_in, n_out, y_t, lw = q
        return (_step_bin_means(e, n_in, n_out, y_t, math.exp(lw)) - ns) / npk

    q0 = [npk, 0.0, y_half, math.log(dy)]
    try:
        sol = least_squares(res, q0, bounds=([0, -npk, cs[0], math.log(1e-3 * dy)],
                                             [3 * npk, npk, cs[-1], math.log(cs[-1] - cs[0] + dy)]))
    except ValueError:
        return bad
    n_in, n_out, y_t, lw = sol.x
    return dict(y_top=float(y_t), w=float(math.exp(lw)), n_in=float(n_in), n_out=float(n_out))


def top_widths(edges, n_blocks, window=None):
    """fit_top on the block-mean profile (peak from it) and on every block: dict of y_top, w with
    ``_err`` (block standard errors; blocks whose fit fails are left out)."""
    n_blocks = np.asarray(n_blocks, float)
    mean = np.nanmean(n_blocks, axis=0)
    c = 0.5 * (np.asarray(edges)[1:] + np.asarray(edges)[:-1])
    y_peak = float(c[int(np.nanargmax(mean))])
    whole = fit_top(edges, mean, y_peak, window)
    per = [fit_top(edges, nb, y_peak, window) for nb in n_blocks]
    out = dict(whole)
    for key in ("y_top", "w"):
        vals = np.array([p[key] for p in per])
        vals = vals[np.isfinite(vals)]
        out[key + "_err"] = float(block_mean(vals)[1]) if vals.size >= 2 else math.nan
    out["y_peak"] = y_peak
    return out


def explained_fraction(w_lab, w_co, w_lab_err=math.nan, w_co_err=math.nan):
    """(w_lab^2 - w_co^2) / w_lab^2 and its error: the part of the top's width (as a variance) that the
    centre-of-mass displacement accounts for."""
    frac = 1.0 - (w_co / w_lab) ** 2
    err = 2.0 * (w_co / w_lab) ** 2 * math.sqrt((w_co_err / w_co) ** 2 + (w_lab_err / w_lab) ** 2)
    return float(frac), float(err)


# ----------------------------------------------------------------------------- one run
#: the window above the cluster's top where the temperature excess is measured (d)
ABOVE_TOP = 10.0


def _edges_from_centres(c):
    c = np.asarray(c, float)
    dy = float(c[1] - c[0])
    return np.concatenate([c - 0.5 * dy, [c[-1] + 0.5 * dy]])


def hydro_on_bins(hydro, H, edges):
    """Bin averages of the solution's n (in d^-2) and T (in T_b) over ``edges`` (d), from its
    uniform resampling (``y_uniform`` in H)."""
    y = hydro["y_uniform"].values * H if "y_uniform" in hydro else hydro["y"].values * H
    n = (hydro["n_uniform"] if "n_uniform" in hydro else hydro["n"]).values * 4 * NU_C / np.pi
    T = (hydro["T_uniform"] if "T_uniform" in hydro else hydro["T"]).values
    fine = np.linspace(edges[0], edges[-1], 20 * (len(edges) - 1) + 1)
    nf = np.interp(fine, y, n, left=np.nan, right=np.nan)
    lT = np.interp(fine, y, np.log(T), left=np.nan, right=np.nan)
    k = np.clip(np.searchsorted(edges, fine, side="right") - 1, 0, len(edges) - 2)
    cnt = np.bincount(k, minlength=len(edges) - 1)
    nb = np.bincount(k, weights=np.nan_to_num(nf), minlength=len(edges) - 1) / np.maximum(cnt, 1)
    Tb = np.exp(np.interp(0.5 * (edges[1:] + edges[:-1]), fine, np.nan_to_num(lT, nan=-700.0)))
    return nb, Tb


def run_oscillation(ds, n_segments=SEGMENTS):
    """f0 sqrt(H/g) (``f0_H``) and Q of a Leidenfrost run's centre-of-mass spectrum, with the segment
    jackknife's errors (``_err``), and whether it is a resonance (dict); NaNs for a run without the
    centre-of-mass series (``com_height`` over ``time``)."""
    if "com_height" not in ds or "time" not in ds.coords and "time" not in ds:
        return {"f0_H": math.nan, "f0_H_err": math.nan, "Q": math.nan, "Q_err": math.nan, "resonance": 0}
    vel = ds["com_velocity"].values if "com_velocity" in ds else None
    osc = oscillation_summary(ds["time"].values, ds["com_height"].values, n_segments, vel)
    scale = math.sqrt(float(ds.attrs["Ly"]) / float(ds.attrs["g"]))
    return {"f0_H": osc["f0"] * scale, "f0_H_err": osc["f0_err"] * scale, "Q": osc["Q"], "Q_err": osc["Q_err"],
            "resonance": int(osc["resonance"])}


def run_summary(ds, hydro=None, n_segments=SEGMENTS):
    """Oscillation and co-moving comparison of one Leidenfrost run (dict of numbers).

    Heights in d, frequencies in cycles per unit time of the run and per sqrt(H/g) (``f0_H``,
    comparable between boxes and gravities), temperatures in T_b.
    """
    H, g, Tb = float(ds.attrs["Ly"]), float(ds.attrs["g"]), float(ds["T_b"])
    vel = ds["com_velocity"].values if "com_velocity" in ds else None
    osc = oscillation_summary(ds["time"].values, ds["com_height"].values, n_segments, vel)
    scale = math.sqrt(H / g)
    out = {"N": int(ds.attrs["N"]), "seed": int(ds.attrs["seed"]), "H": H, "L": float(ds.attrs["Lx"]),
           "t_measurement": float(ds.attrs["t_measurement"]), "segments": osc["segments"]}
    for k in ("f0", "period", "gamma", "Q", "amplitude", "rms", "f_peak"):
        out[k], out[k + "_err"] = osc[k], osc[k + "_err"]
    out["resonance"] = int(osc["resonance"])
    out["f0_H"], out["f0_H_err"] = osc["f0"] * scale, osc["f0_err"] * scale
    out["periods_measured"] = out["t_measurement"] / osc["period"]
    if "f_moment" in osc:
        out["f_moment"], out["f_moment_err"] = osc["f_moment"], osc["f_moment_err"]
    out["kurtosis"], out["kurtosis_err"] = osc["kurtosis"], osc["kurtosis_err"]
    lab = top_widths(ds["y_edges"].values, ds["n_block"].values)
    e_co = _edges_from_centres(ds["y_co"].values)
    co = top_widths(e_co, ds["n_co_block"].values)
    for name, t in (("lab", lab), ("co", co)):
        for k in ("y_top", "w"):
            out[f"{k}_{name}"], out[f"{k}_{name}_err"] = t[k], t[k + "_err"]
    out["explained_width"], out["explained_width_err"] = explained_fraction(
        lab["w"], co["w"], lab["w_err"], co["w_err"])
    # the rms displacement the widths imply, against the measured one
    out["w_excess"] = math.sqrt(max(lab["w"] ** 2 - co["w"] ** 2, 0.0))
    if hydro is not None and int(hydro.attrs.get("converged", 1)):
        nh, Th = hydro_on_bins(hydro, H, ds["y_edges"].values)
        hy = fit_top(ds["y_edges"].values, nh, lab["y_peak"])
        out["y_top_hydro"], out["w_hydro"] = hy["y_top"], hy["w"]
        out.update(_temperature_excess(ds, hydro, H, Tb, lab["y_top"]))
    return out, osc


def _temperature_excess(ds, hydro, H, Tb, y_top):
    """Mean ln(T_MD / T_hydro) over the bins within ABOVE_TOP above the cluster's top, lab and co-moving
    frames, and the part of the lab excess the co-moving frame removes."""
    yh = hydro["y_uniform"].values * H
    lTh = np.log(hydro["T_uniform"].values)
    res = {}
    for name, yv, Tv in (("lab", ds["y"].values, ds["T"].values), ("co", ds["y_co"].values, ds["T_co"].values)):
        sel = (yv > y_top) & (yv <= y_top + ABOVE_TOP) & np.isfinite(Tv) & (Tv > 0) & (yv <= H)
        if not sel.any():
            res[f"lnT_excess_{name}"] = math.nan
            continue
        res[f"lnT_excess_{name}"] = float(np.mean(np.log(Tv[sel] / Tb) - np.interp(yv[sel], yh, lTh)))
    lab, co = res["lnT_excess_lab"], res["lnT_excess_co"]
    res["explained_T_excess"] = 1.0 - co / lab if np.isfinite(lab) and lab != 0 else math.nan
    # and inside the cluster, at the density peak
    k = int(np.nanargmax(ds["nu_profile"].values))
    yk = float(ds["y"].values[k])
    kc = int(np.argmin(np.abs(ds["y_co"].values - yk)))
    res["T_peak_lab"] = float(ds["T"].values[k]) / Tb
    res["T_peak_co"] = float(ds["T_co"].values[kc]) / Tb
    res["T_peak_hydro"] = float(np.exp(np.interp(yk, yh, lTh)))
    return res
