"""Each scene's headline measurement computed from its recorded series, for any number of samples.

One function per scene. The scene calls it on its whole measurement to fill its output;
the error-against-run-time study calls it on prefixes of the series stored in the run file,
and a run with a target error calls it while it measures; so every error bar, curve and
stopping decision comes from one estimator. Each function takes the series up to sample n
(row 0 is the start of measurement) and the blocks as sample ranges ``(a, b]`` from
``blocks.split_blocks(n, B)``.

``HEADLINE``: the quantity each scene's precision refers to (its relative standard error is
what ``--target-error`` asks for), and the other quantities whose error-against-time curves the
study draws.
"""
from __future__ import annotations

import numpy as np

from ..leidenfrost_parameters import gravity_parameter
from . import wallfit
from .blocks import block_mean, jackknife_error, rate_error, split_blocks
from .profiles import block_profiles, nan_block_mean

#: scene -> (headline quantity, other quantities with curves)
HEADLINE = {
    "eos": ("Z", ()),
    "cooling": ("I_haff", ("t0", "I_direct")),
    "conduction": ("kappa", ("kappa_bottom", "kappa_top")),
    "helfand": ("kappa", ()),
    "leidenfrost": ("T_b", ("F", "com_mean", "nu_peak", "y_top")),
}


def prefix_blocks(n, blocks):
    """The blocks of the first n samples: ``blocks`` near-equal ranges (a, b] (row 0 is the start)."""
    return split_blocks(n, blocks)


# -- eos: the collisional virial in a periodic box ---------------------------------------------
def eos_virial(t, virial_xx, virial_yy, temperature, N, area, blocks):
    """Z = P / (n T) from the collisional virial, P A = N T + W / (2 t) per block, and its error from
    the variance of the virial's increments against the lag (``blocks.rate_error``: the virial is a
    random walk plus the crystal's bounded collective vibration, which anticorrelates consecutive
    blocks and makes the block error too large).

    Returns dict with per-block ``P``, ``P_xx``, ``P_yy``, ``Z`` arrays (``*_blk``), ``Z``,
    ``Z_err`` (the validated error), ``Z_err_blocks``, ``T_blk``, ``T_mean`` and the fit's
    ``two_d``, ``two_s2``.
    """
    t = np.asarray(t, float)
    T = np.asarray(temperature, float)
    n = N / area
    T_blk = np.array([T[a + 1:b + 1].mean() for a, b in blocks])
    dt = np.array([t[b] - t[a] for a, b in blocks])
    dWxx = np.array([virial_xx[b] - virial_xx[a] for a, b in blocks])
    dWyy = np.array([virial_yy[b] - virial_yy[a] for a, b in blocks])
    P_blk = (N * T_blk + 0.5 * (dWxx + dWyy) / dt) / area
    Z_blk = P_blk / (n * T_blk)
    Z, Z_err_blocks = block_mean(Z_blk)
    last = blocks[-1][1]
    W = 0.5 * (np.asarray(virial_xx[:last + 1]) + np.asarray(virial_yy[:last + 1]))
    T_mean = float(np.mean(T[1:last + 1]))
    w_err, two_d, two_s2 = rate_error(t[:last + 1], W)
    return dict(Z=float(Z), Z_err=float(w_err / (N * T_mean)), Z_err_blocks=float(Z_err_blocks), Z_blk=Z_blk,
                P_blk=P_blk, T_blk=T_blk, dt=dt, dWxx=dWxx, dWyy=dWyy, T_mean=T_mean, two_d=two_d, two_s2=two_s2)


# -- cooling: Haff's law --------------------------------------------------------------------
def haff_cooling(t, temperature, dissipated, n, r, blocks):
    """Haff time t0 and the rescaled loss I / ((1 - r) T^1.5) per block, two ways.

    Haff: T^-1/2 is linear in t with slope s = 1 / (t0 sqrt(T0)), and I_haff = 2 n s / (1 - r);
    direct: the energy dissipated in collisions over the block, divided by its mean T^1.5. The
    values are block means; errors are the blocks' standard errors (t0's from s's).
    """
    t = np.asarray(t, float)
    T = np.asarray(temperature, float)
    D = np.asarray(dissipated, float)
    s_blk = np.array([(T[b] ** -0.5 - T[a] ** -0.5) / (t[b] - t[a]) for a, b in blocks])
    I_haff_blk = 2.0 * n * s_blk / (1.0 - r)
    I_dir_blk = []
    for a, b in blocks:
        T15 = np.trapezoid(T[a:b + 1] ** 1.5, t[a:b + 1]) / (t[b] - t[a])
        I_dir_blk.append(n * (D[b] - D[a]) / (t[b] - t[a]) / ((1.0 - r) * T15))
    I_dir_blk = np.array(I_dir_blk)
    s, s_err = block_mean(s_blk)
    t0 = 1.0 / (s * np.sqrt(T[0]))
    I_h, I_h_err = block_mean(I_haff_blk)
    I_d, I_d_err = block_mean(I_dir_blk)
    return dict(t0=float(t0), t0_err=float(t0 * s_err / s), I_haff=float(I_h), I_haff_err=float(I_h_err),
                I_direct=float(I_d), I_direct_err=float(I_d_err), s_blk=s_blk, I_haff_blk=I_haff_blk,
                I_direct_blk=I_dir_blk)


# -- conduction: kappa at the thermal walls -----------------------------------------------------
def conduction_kappa(y, sample_sums, t, energy_bottom, energy_top, blocks, height, width, bin_area, r, nu_bulk,
                     window, skip):
    """kappa at each wall (``wallfit.wall_kappa``) from per-sample profile sums and the walls'
    cumulative energies: block T^1.5 profiles, block fluxes per unit wall length, jackknife errors.

    ``sample_sums``: fields of ``profiles.FIELDS`` with one row per sample, row 0 the start of
    measurement. Returns wall_kappa's dict plus ``T15_blk``, ``T_blk``, ``n_blk``, ``flux_bottom_blk``,
    ``flux_top_blk``.
    """
    from .blocks import rate_per_block

    rows = {f: np.asarray(v)[1:] for f, v in sample_sums.items()}
    n_blk, T_blk = block_profiles(rows, blocks, bin_area)
    T15_blk = T_blk ** 1.5
    qb = rate_per_block(t, energy_bottom, blocks, per=width)
    qt = rate_per_block(t, energy_top, blocks, per=width)
    out = wallfit.wall_kappa(y, T15_blk, qb, qt, height, r, nu_bulk, window=window, skip=skip)
    out.update(T15_blk=T15_blk, T_blk=T_blk, n_blk=n_blk, flux_bottom_blk=qb, flux_top_blk=qt)
    return out


# -- the Leidenfrost state ------------------------------------------------------------------------
def leidenfrost_state(sub_block_sums, sub_block_samples, groups, edges, width, g, com_height, com_blocks):
    """T_b, F, the peak area fraction and the cluster's top from block profiles, and the mean
    centre-of-mass height, with block errors.

    ``sub_block_sums``: fields of ``profiles.FIELDS`` per sub-block (rows) and bin; ``groups``: the
    blocks as ranges of sub-blocks [a, b); ``sub_block_samples``: samples per sub-block. T_b is
    the gas temperature in the first bin above the wall (blocks whose first bin saw at most one
    disk are left out); F = g H / T_b with H the box height (edges[-1]); the peak is the highest
    bin of the block-mean area fraction, its error that bin's block error; the cluster's top
    (``y_top``, in d) is the upper half-maximum height of the mean profile (NaN where it touches the
    lid), its error the delete-one jackknife over blocks. ``com_height``: the per-sample series (row 0 the start), ``com_blocks`` its blocks.
    """
    samples = np.asarray(sub_block_samples, float)
    per_block = np.array([samples[a:b].sum() for a, b in groups])
    bin_area = (edges[1] - edges[0]) * width
    n_blk, T_blk = block_profiles(sub_block_sums, groups, bin_area, per_block)
    Tb_blk = T_blk[:, 0]
    ok = np.isfinite(Tb_blk)
    Tb, Tb_err = block_mean(Tb_blk[ok]) if ok.sum() >= 2 else (np.nan, np.nan)
    H = float(edges[-1])
    F = gravity_parameter(g, H, Tb)
    y = 0.5 * (edges[1:] + edges[:-1])
    nu_blk = n_blk * np.pi / 4
    nu_mean, nu_err = block_mean(nu_blk)
    k = int(np.nanargmax(nu_mean))
    # the top of the time-averaged profile (as the validation report's), delete-one jackknife over blocks
    y_top = _top(y, nu_mean)
    nb = len(nu_blk)
    loo = [_top(y, (nu_mean * nb - nu_blk[j]) / (nb - 1)) for j in range(nb)] if nb >= 2 else []
    y_top_err = jackknife_error(loo) if loo and np.all(np.isfinite(loo)) else np.nan
    com = np.asarray(com_height, float)
    com_blk = np.array([com[a + 1:b + 1].mean() for a, b in com_blocks])
    com_mean, com_err = block_mean(com_blk)
    return dict(T_b=float(Tb), T_b_err=float(Tb_err), F=float(F), F_err=float(F * Tb_err / Tb),
                nu_peak=float(nu_mean[k]), nu_peak_err=float(nu_err[k]), y_peak=float(y[k]),
                y_top=float(y_top), y_top_err=float(y_top_err), com_mean=float(com_mean), com_mean_err=float(com_err),
                n_blk=n_blk, T_blk=T_blk, per_block=per_block, com_blk=com_blk)


def _top(y, nu):
    """Upper half-maximum height of one area-fraction profile (NaN where it has no clear peak)."""
    from ..cluster import half_maximum_heights

    if not np.any(np.isfinite(nu)) or np.nanmax(nu) <= 0:
        return np.nan
    k = int(np.nanargmax(nu))
    try:
        return float(half_maximum_heights(y, np.nan_to_num(nu), k)[1])
    except (ValueError, IndexError):
        return np.nan


def headline_value(scene, result):
    """(value, standard error) of ``scene``'s headline quantity in a result dict of this module."""
    q = HEADLINE[scene][0]
    return result[q], result[f"{q}_err"]


__all__ = ["HEADLINE", "prefix_blocks", "eos_virial", "haff_cooling", "conduction_kappa", "leidenfrost_state",
           "headline_value", "nan_block_mean"]
