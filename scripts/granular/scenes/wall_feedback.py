"""Feedback of a thermal wall's temperature on the gas temperature measured next to it.

A Leidenfrost run is specified by F = m g H / T_b, where T_b is the gas temperature in
the first bin above the thermal wall, not the wall's own setting (there is a
temperature jump at the wall). T_b / T_wall is about 0.6 in the Fig. 5 case and 0.68 in
Fig. 7, but not quite constant: the state changes with T_wall (F with it), and measured
T_b ~ T_wall^beta with beta about 0.9 (Fig. 7) to 1.5 (Fig. 5). What limits the
tolerance is the noise of T_b: a few gas disks sit in the first bin at a time, and their
temperature decorrelates within a few time units, so a chunk of equilibration holds a
few thousand independent samples (T_b to 3-5% per 1000 collisions per particle at N = 3000).

The controller therefore fits one local model to every chunk after the transient (its T_b
from the sums of all its samples, the error by the jackknife over 10 sub-blocks),
ln T_b = a + beta ln(T_wall / T_target) (relative to the requested T_b = T_target), with a
prior on the slope (beta = 1.2 +- 0.5) that decides while all data sit at one wall
temperature, and sets T_wall where the model gives the target. Pooling through the model
keeps the data taken before a change (a plain pooled ratio would carry the old wall's
state), and the fitted slope makes the update converge where a plain ratio update
overshoots (beta > 1) or creeps (beta < 1). The first two chunks are the transient (the
melt of the initial lattice and the cluster's first rise: in the Fig. 7 case at N = 3000
chunks of 1000 collisions per particle gave T_b / T_wall = 0.41, 0.61, then 0.65-0.70 +- 0.03);
they are reported but neither pooled nor used to steer.

After each chunk the model's prediction at the current wall temperature is compared
with the request: the wall changes only when the request lies outside both half the
tolerance and the prediction's standard error (a dead band: needless changes perturb the
state the measurement starts from), and never after the last chunk, whose prediction is
the one reported for the frozen value. Everything the controller holds is plain floats,
so it goes into a checkpoint as JSON and a resumed run continues with the same bits.
"""
from __future__ import annotations

import math

import numpy as np

from ..estimators.blocks import jackknife_error


#: T_b / T_wall used for the first guess of the wall temperature (measured 0.60-0.69 in
#: the paper's two cases at N = 3000-10000; the first update corrects the rest)
INITIAL_RATIO = 0.65
#: prior on d ln T_b / d ln T_wall near the request (Fig. 7: 0.9 +- 0.45; Fig. 5: about 1.5)
BETA_PRIOR, BETA_PRIOR_SD = 1.2, 0.5
#: bounds of the fitted slope and of one change of T_wall (factor): no wild extrapolation
BETA_RANGE = (0.3, 3.0)
MAX_STEP = 1.4
#: chunks without a change of the wall before a detected equilibration may end
SETTLED_CHUNKS = 3


def bin_temperature(count, sum_vx, sum_vy, sum_v2):
    """Temperature of disks pooled over samples, (1/2)(sum |v|^2 - |sum v|^2 / c)/(c - 1); NaN for c < 2.

    The same estimator as the run's profiles (Bessel's c - 1 for the bin's own mean velocity).
    """
    if count < 2:
        return math.nan
    return 0.5 * (sum_v2 - (sum_vx ** 2 + sum_vy ** 2) / count) / (count - 1)


def pooled_temperature(sub_blocks):
    """T of a chunk from its sub-blocks' sums pooled, and the jackknife error over sub-blocks.

    Pooling before dividing matters: the estimator's bias is -T g / c for c disk-samples that are
    correlated over g samples (the same disk seen again), -1/c_eff: a few % for one sub-block of a
    short chunk, ten times less for the whole chunk, negligible for a measurement block.
    """
    S = np.asarray(sub_blocks, float).reshape(-1, 4)
    T = bin_temperature(*S.sum(axis=0))
    k = S.shape[0]
    if k < 2 or not np.isfinite(T):
        return T, math.nan
    jk = np.array([bin_temperature(*(S.sum(axis=0) - S[i])) for i in range(k)])
    if not np.all(np.isfinite(jk)):
        return T, math.nan
    return T, jackknife_error(jk)


def fit_local_model(x, y, s):
    """Weighted fit of y = a + beta x with a Gaussian prior on beta (see the module docstring).

    One point per chunk: ``x`` = ln(T_wall / T_target), ``y`` = ln(T_b / T_target) and its standard
    error ``s``. With more points than parameters the covariance is scaled up by chi^2 per degree of
    freedom when that exceeds 1 (chunks scatter more than their own errors say). Returns
    (a, beta, covariance 2x2) or None without a point.
    """
    x, y, s = (np.asarray(v, float) for v in (x, y, s))
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(s) & (s > 0)
    x, y, s = x[ok], y[ok], s[ok]
    if x.size == 0:
        return None
    w = 1.0 / s ** 2
    A = np.array([[w.sum(), (w * x).sum()], [(w * x).sum(), (w * x * x).sum() + 1.0 / BETA_PRIOR_SD ** 2]])
    b = np.array([(w * y).sum(), (w * x * y).sum() + BETA_PRIOR / BETA_PRIOR_SD ** 2])
    cov = np.linalg.inv(A)
    a, beta = cov @ b
    if x.size > 2:
        chi2 = float(np.sum(w * (y - a - beta * x) ** 2)) / (x.size - 2)
        cov = cov * max(1.0, chi2)
    return float(a), float(beta), cov


class WallFeedback:
    """State and decisions of the wall-temperature feedback (see the module docstring).

    ``T_target``: the requested T_b; ``T_wall``: the starting wall temperature; ``tol``: the
    relative tolerance on T_b (= on F); ``n_chunks``: chunks of equilibration; ``skip``: leading
    chunks that are transient.
    """

    def __init__(self, T_target, T_wall, tol, n_chunks=10, skip=2):
        self.T_target = float(T_target)
        self.T_wall = float(T_wall)
        self.T_wall_initial = float(T_wall)
        self.tol = float(tol)
        self.n_chunks = int(n_chunks)
        self.skip = int(skip)
        self.iterations = 0
        self.x, self.y, self.s = [], [], []   # one point per pooled chunk: ln(T_w/T_t), ln(T_b/T_t), error
        self.history = []                          # one dict per chunk

    # -- decisions ------------------------------------------------------------
    def chunk_done(self, chunk, sub_blocks):
        """Record a chunk's sub-block sums (count, sum vx, sum vy, sum v2) of the first bin, all taken
        at the current T_wall; return the wall temperature for the next chunk."""
        T_chunk, T_chunk_err = pooled_temperature(sub_blocks)
        if chunk >= self.skip and np.isfinite(T_chunk) and T_chunk > 0 and np.isfinite(T_chunk_err):
            self.x.append(math.log(self.T_wall / self.T_target))
            self.y.append(math.log(T_chunk / self.T_target))
            self.s.append(T_chunk_err / T_chunk)
        dev, sigma, beta = self.prediction(self.T_wall)
        T_used = self.T_wall
        changed = False
        settled = bool(np.isfinite(dev) and abs(dev) <= max(0.5 * self.tol, sigma))
        if np.isfinite(dev) and not settled and chunk < self.n_chunks - 1:
            a = math.log1p(dev) - beta * math.log(self.T_wall / self.T_target)   # the model's intercept
            T_new = self.T_target * math.exp(-a / beta)
            self.T_wall = min(max(T_new, self.T_wall / MAX_STEP), self.T_wall * MAX_STEP)
            self.iterations += 1
            changed = True
        if not np.isfinite(dev):  # the transient: the chunk's own numbers, for the record
            dev = T_chunk / self.T_target - 1 if np.isfinite(T_chunk) else math.nan
            sigma = T_chunk_err / self.T_target if np.isfinite(T_chunk_err) else math.nan
        within = bool(np.isfinite(dev) and abs(dev) <= max(self.tol, sigma if np.isfinite(sigma) else 0.0))
        self.history.append(dict(chunk=int(chunk), T_wall=T_used, T_b_chunk=float(T_chunk),
                                 T_b_chunk_err=float(T_chunk_err), deviation=float(dev), sigma=float(sigma),
                                 beta=float(beta), within=within, changed=changed, pooled=chunk >= self.skip))
        return self.T_wall

    def prediction(self, T_wall):
        """(T_b predicted at T_wall / T_target - 1, its standard error, slope) from the pooled model;
        NaNs before there are pooled data."""
        fit = fit_local_model(self.x, self.y, self.s)
        if fit is None:
            return math.nan, math.nan, math.nan
        a, beta, cov = fit
        beta = min(max(beta, BETA_RANGE[0]), BETA_RANGE[1])
        xw = math.log(T_wall / self.T_target)
        ln_pred = a + beta * xw
        var = cov[0, 0] + xw * xw * cov[1, 1] + 2 * xw * cov[0, 1]
        return math.expm1(ln_pred), math.exp(ln_pred) * math.sqrt(max(var, 0.0)), beta

    @property
    def settled(self):
        """Settled enough to end a detected equilibration: the wall unchanged after the last
        ``SETTLED_CHUNKS`` chunks and the prediction at it within the tolerance, with an error no larger
        than the tolerance (the precision target on F: its error falls as 1/sqrt(equilibration))."""
        h = self.history[-SETTLED_CHUNKS:]
        if len(h) < SETTLED_CHUNKS or any(x["changed"] for x in h) or not all(x["pooled"] for x in h):
            return False
        last = h[-1]
        return bool(np.isfinite(last["deviation"]) and abs(last["deviation"]) <= self.tol
                    and np.isfinite(last["sigma"]) and last["sigma"] <= self.tol)

    @property
    def converged(self):
        """The last chunk's prediction lies within the tolerance or its own error of the request."""
        return bool(self.history and self.history[-1]["within"])

    def F_reached(self, F_target):
        """(F the model predicts at the frozen wall, its standard error)."""
        dev, sigma, _ = self.prediction(self.T_wall)
        return F_target / (1 + dev), F_target * sigma / (1 + dev) ** 2

    # -- checkpoints ----------------------------------------------------------
    def state(self):
        return dict(T_target=self.T_target, T_wall=self.T_wall, T_wall_initial=self.T_wall_initial,
                    tol=self.tol, n_chunks=self.n_chunks, skip=self.skip, iterations=self.iterations,
                    x=list(self.x), y=list(self.y), s=list(self.s), history=list(self.history))

    @classmethod
    def from_state(cls, d):
        fb = cls(d["T_target"], d["T_wall_initial"], d["tol"], d["n_chunks"], d["skip"])
        fb.T_wall = float(d["T_wall"])
        fb.iterations = int(d["iterations"])
        fb.x = [float(v) for v in d["x"]]
        fb.y = [float(v) for v in d["y"]]
        fb.s = [float(v) for v in d["s"]]
        fb.history = [dict(h) for h in d["history"]]
        return fb
