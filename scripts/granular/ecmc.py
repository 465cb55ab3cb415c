"""Pressure of hard disks by event-chain Monte Carlo: an estimate independent of the EDMD engine.

Straight event-chain Monte Carlo (Bernard, Krauth and Wilson, Phys. Rev. E 80, 056704, 2009)
samples the uniform distribution of non-overlapping configurations of N unit disks in a
periodic box, the same configurational ensemble that the elastic EDMD runs sample, but with no
velocities, no collision times and no virial. One chain picks a disk at random and moves it
along +x (or +y, the chains alternate) until it touches another disk, which then moves on in
the same direction with what is left of the chain's total displacement ``ell``, and so on.

The pressure comes from the chains' lifts (Michel, Kapfer and Krauth, J. Chem. Phys. 140,
054116, 2014): with the projected distance between the two centres at each lift,
dx = sqrt(1 - b^2) for a perpendicular offset b,

    Z = beta P / rho = < ell + sum over the chain's lifts of dx > / ell,

exact for the finite periodic system at any chain length. The EDMD virial at the same N in the
same box measures the same configurations (both weight every allowed configuration equally), with
one difference of ensemble: MD conserves the total momentum (zero), so its kinetic energy is shared
by N - 1 particles' degrees of freedom while its Z is referred to T = KE / N; collision rate and
momentum transfer both follow the kinetic temperature KE / (N - 1), so MD's collisional part is
N / (N - 1) times the canonical one (``canonical_from_md``): 0.45% of Z at N = 224, nu = 0.80, which
tests/unit/test_ecmc.py resolves, and 0.03-0.05% at N = 2016 (docs/validation.md).
With that, the two estimates test each other's algorithms, and either tests a published equation
of state.

Numerical notes: positions are kept in [0, L); a chain's search for the next contact scans
the grid columns ahead of the active disk (cells at least one diameter wide, three rows
cover every disk whose centre lies within one diameter of the line of motion) and stops at
the first column that cannot hold an earlier contact, so a chain costs O(lifts). A contact
that round-off places slightly behind the active disk (overlap ~1e-15) is taken at distance 0.
"""
import time

import numba as nb
import numpy as np

from .engine.rng import next_u64, seed_state
from .engine.initial import triangular

#: room in each cell of the grid (cells are at least one diameter wide; a dense crystal puts
#: at most about 5 centres in a cell of width 1.5)
CELL_CAPACITY = 16


def _grid(L):
    """Cells along an axis of length L: at least one diameter wide, at least 3 (a periodic axis)."""
    n = max(int(np.floor(L)), 3)
    if L / n < 1.0:
        raise ValueError(f"box length {L:.4g}: event-chain Monte Carlo needs at least 3 diameters per periodic axis")
    return n


@nb.njit(cache=True, inline="always")
def _cell(p, w, n):
    k = int(p / w)
    return min(max(k, 0), n - 1)


@nb.njit(cache=True, inline="always")
def _append(i, c, cell_n, cell_list, cell_of, slot):
    """File disk i under cell c; False if the cell is full (overlapping disks)."""
    if cell_n[c] >= cell_list.shape[1]:
        return False
    cell_list[c, cell_n[c]] = i
    slot[i] = cell_n[c]
    cell_n[c] += 1
    cell_of[i] = c
    return True


@nb.njit(cache=True)
def _file(pos, w0, w1, n0, n1, cell_n, cell_list, cell_of, slot):
    cell_n[:] = 0
    for i in range(pos.shape[0]):
        if not _append(i, _cell(pos[i, 1], w1, n1) * n0 + _cell(pos[i, 0], w0, n0), cell_n, cell_list, cell_of, slot):
            return False
    return True


@nb.njit(cache=True, inline="always")
def _move_cell(i, nc, cell_n, cell_list, cell_of, slot):
    c = cell_of[i]
    if nc == c:
        return True
    last = cell_list[c, cell_n[c] - 1]
    cell_list[c, slot[i]] = last
    slot[last] = slot[i]
    cell_n[c] -= 1
    return _append(i, nc, cell_n, cell_list, cell_of, slot)


@nb.njit(cache=True)
def _chains(pos, box, ncell, cell_n, cell_list, cell_of, slot, rng, ell, n_chains, first_axis, out):
    """Run ``n_chains`` chains of displacement ell (axes alternating from ``first_axis``); out[k] is
    chain k's estimate (ell + sum of lifts' dx) / ell. Returns the number of lifts, or -1 if a cell
    overflows (overlapping disks)."""
    N = pos.shape[0]
    n0, n1 = ncell[0], ncell[1]
    w = np.empty(2)
    w[0] = box[0] / n0
    w[1] = box[1] / n1
    lifts = 0
    for k in range(n_chains):
        a = (first_axis + k) % 2  # axis of motion
        b = 1 - a
        La, Lb = box[a], box[b]
        na = ncell[a]
        nb_ = ncell[b]
        wa = w[a]
        i = np.int64(next_u64(rng) % np.uint64(N))
        left = ell
        lifted = 0.0
        while left > 0.0:
            pa = pos[i, a]
            pb = pos[i, b]
            ka = _cell(pa, wa, na)
            kb = _cell(pb, w[b], nb_)
            best = np.inf
            jbest = -1
            reach_best = 0.0
            # columns ahead along a; a column whose near edge lies 1 + min(best, left) ahead or more can
            # hold no earlier contact; each column once (the last one, just behind, is left for later)
            limit = np.inf  # the scan has seen every contact closer than this
            for o in range(na):
                edge = (ka + o) * wa - pa  # from the active centre to this column's near edge
                if o > 0 and edge - 1.0 >= min(best, left):
                    break
                if o == na - 1:
                    limit = edge - 1.0  # every column scanned once: contacts beyond are not known yet
                    break
                col = (ka + o) % na
                shift = La if ka + o >= na else 0.0
                for ob in range(-1, 2):
                    kbb = (kb + ob + nb_) % nb_
                    c = kbb * n0 + col if a == 0 else col * n0 + kbb
                    for q in range(cell_n[c]):
                        j = cell_list[c, q]
                        if j == i:
                            continue
                        db = pos[j, b] - pb
                        if db > 0.5 * Lb:
                            db -= Lb
                        elif db < -0.5 * Lb:
                            db += Lb
                        if db * db >= 1.0:
                            continue
                        da = pos[j, a] + shift - pa
                        if da <= 0.0:
                            continue  # behind, in the active disk's own column
                        reach = np.sqrt(1.0 - db * db)
                        s = max(da - reach, 0.0)
                        if s < best:
                            best = s
                            jbest = j
                            reach_best = reach
            contact = best <= left and best <= limit
            step = best if contact else min(left, max(limit, 0.0))
            p_new = pa + step
            if p_new >= La:
                p_new -= La
            pos[i, a] = p_new
            left -= step
            c_new = _cell(pos[i, 1], w[1], n1) * n0 + _cell(pos[i, 0], w[0], n0)
            if not _move_cell(i, c_new, cell_n, cell_list, cell_of, slot):
                return -1
            if contact:
                lifted += reach_best  # the centres' distance along a at contact
                lifts += 1
                i = jbest
        out[k] = (ell + lifted) / ell
    return lifts


@nb.njit(cache=True)
def min_distance(pos, box):
    """Smallest periodic centre distance over all pairs (O(N^2); a check for tests and small runs)."""
    best2 = np.inf
    for i in range(pos.shape[0]):
        for j in range(i + 1, pos.shape[0]):
            dx = pos[j, 0] - pos[i, 0]
            dx -= box[0] * np.round(dx / box[0])
            dy = pos[j, 1] - pos[i, 1]
            dy -= box[1] * np.round(dy / box[1])
            best2 = min(best2, dx * dx + dy * dy)
    return np.sqrt(best2)


def canonical_from_md(Z_md, N):
    """The canonical (Monte Carlo) Z of N disks from an EDMD virial Z at zero total momentum:
    1 + (Z_md - 1) (N - 1) / N (the kinetic temperature is KE / (N - 1), the reported T is KE / N)."""
    return 1.0 + (np.asarray(Z_md, dtype=float) - 1.0) * (N - 1.0) / N


class EventChainDisks:
    """N unit disks in a periodic box [0, Lx) x [0, Ly), sampled by straight event chains.

    ``positions`` (N, 2) must not overlap. ``ell``: each chain's total displacement (diameters);
    the estimator is unbiased at any ell, ell only sets how fast the chain mixes and how noisy one
    chain's estimate is. ``seed`` fixes the random disk choices, so a run is reproducible.
    """

    def __init__(self, positions, Lx, Ly, ell=1.0, seed=1):
        pos = np.array(positions, dtype=np.float64, order="C")
        if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] < 2:
            raise ValueError("positions must have shape (N, 2) with N >= 2")
        if not (np.isfinite(ell) and ell > 0):
            raise ValueError(f"ell={ell}: the chain length must be positive")
        self.box = np.array([float(Lx), float(Ly)])
        self.ncell = np.array([_grid(Lx), _grid(Ly)], dtype=np.int64)
        if ell >= min(Lx, Ly) - 2.0:
            raise ValueError(f"ell={ell}: a chain must be shorter than the box less two diameters ({min(Lx, Ly) - 2:.3g})")
        self.pos = np.mod(pos, self.box)
        self.ell = float(ell)
        self.N = pos.shape[0]
        nc = int(self.ncell[0] * self.ncell[1])
        self.cell_n = np.zeros(nc, dtype=np.int64)
        self.cell_list = np.zeros((nc, CELL_CAPACITY), dtype=np.int64)
        self.cell_of = np.zeros(self.N, dtype=np.int64)
        self.slot = np.zeros(self.N, dtype=np.int64)
        self.rng = seed_state(seed)
        self.chains_done = 0
        self.lifts = 0
        if not _file(self.pos, self.box[0] / self.ncell[0], self.box[1] / self.ncell[1], self.ncell[0], self.ncell[1],
                     self.cell_n, self.cell_list, self.cell_of, self.slot):
            raise ValueError("initial positions overfill a grid cell (overlapping disks?)")

    @property
    def area_fraction(self):
        return self.N * np.pi / 4.0 / (self.box[0] * self.box[1])

    def run(self, n_chains):
        """Run n_chains chains; returns each chain's estimate of Z (their mean is the estimate)."""
        out = np.empty(int(n_chains))
        lifts = _chains(self.pos, self.box, self.ncell, self.cell_n, self.cell_list, self.cell_of, self.slot, self.rng,
                        self.ell, int(n_chains), self.chains_done % 2, out)
        if lifts < 0:
            raise RuntimeError("a grid cell overflowed: the disks overlap (a fault in the chains)")
        self.chains_done += int(n_chains)
        self.lifts += int(lifts)
        return out


#: bytes per disk: the lattice's positions and the sampler's copies (float64 pairs), its cell and slot
#: indices (int64), with room for numpy's temporaries while the lattice is built
BYTES_PER_DISK = 4 * 16 + 2 * 8
#: bytes per grid cell of unit area: its disk count and CELL_CAPACITY slots (int64)
BYTES_PER_CELL = 8 * (1 + CELL_CAPACITY)
#: the fewest lifts a block must expect for the block means' scatter to be an error bar
MIN_LIFTS_PER_BLOCK = 100


#: a run's defaults (``scripts/ecmc_pressure.py``, the config's ``eos.ecmc``): measured sweeps (a sweep
#: is N chains), sweeps discarded first, and the blocks whose means' scatter is Z's error
SWEEPS = 100
EQUILIBRATE = 50
BLOCKS = 20


def default_ell(N):
    """The default chain displacement, sqrt(N)/4 diameters (at least 1)."""
    return max(1.0, 0.25 * np.sqrt(N))


def chains_per_block(N, sweeps, blocks):
    """Chains of one measured block (a sweep is N chains), at least 1."""
    return max(int(round(float(sweeps) * N / blocks)), 1)


def memory_bytes(nu, N, sweeps, blocks, aspect=1.0):
    """Peak bytes of :func:`pressure` from its arguments alone (nothing allocated): dict with
    ``disks``, ``cells`` (the grid over the box's area N pi / (4 nu)) and ``chains`` (one float per
    chain of the longest call of ``EventChainDisks.run``: a block, or a sweep of equilibration)."""
    N = float(N)
    area = N * np.pi / 4.0 / float(nu)
    longest = max(chains_per_block(N, sweeps, blocks), N)
    return {"disks": BYTES_PER_DISK * N, "cells": BYTES_PER_CELL * area, "chains": 8.0 * longest}


def expected_lifts_per_block(nu, N, sweeps, blocks, ell):
    """The lifts one block expects, about: each chain lifts at least ell (Z - 1) times on average
    (Z = 1 + <sum of the lifts' dx> / ell, and each dx <= 1), with Z from the closures' equation of
    state (an estimate of the hard-disk Z: 15% above the measured one at nu = 0.70, in the melting
    region), so the count is good to a factor of order one, enough to refuse chains that lift
    far too rarely."""
    from .closures import Z

    return chains_per_block(N, sweeps, blocks) * float(ell) * (float(Z(float(nu))) - 1.0)


def pressure(nu, N, sweeps=SWEEPS, equilibrate=EQUILIBRATE, blocks=BLOCKS, ell=None, seed=1, aspect=1.0, progress=None):
    """Z = beta P / rho of N hard disks at area fraction nu by event-chain Monte Carlo.

    The box is the one the EDMD equation-of-state scene builds (a periodic box around a strain-free
    triangular lattice, ``initial.triangular``), started from that lattice. A sweep is N chains
    (every disk starts about one chain); ``equilibrate`` sweeps are discarded, then ``sweeps`` are
    cut into ``blocks`` blocks, and the error is the block means' standard error. ``ell`` defaults to
    sqrt(N)/4 diameters (long chains move the crystal's long-wavelength modes; Krauth's group uses
    chains of order the box size). Returns a dict with Z, its error, the block means, the lattice's
    exact nu and N, the number of lifts and the CPU time.

    Failure modes: ValueError for nu outside (0, nu_c), a box under 3 diameters, ell too long;
    RuntimeError if the chains ever overfill a cell (overlap: a fault, never seen).
    """
    lat = triangular(int(N), float(nu), float(aspect))
    if ell is None:
        ell = default_ell(lat.N)
    mc = EventChainDisks(lat.positions, lat.Lx, lat.Ly, ell=ell, seed=seed)
    t0 = time.process_time()
    per_block = chains_per_block(lat.N, sweeps, blocks)
    for _ in range(int(equilibrate)):
        mc.run(lat.N)
    means = np.empty(blocks)
    for k in range(blocks):
        means[k] = mc.run(per_block).mean()
        if progress is not None:
            progress(k + 1, blocks)
    Z = float(means.mean())
    err = float(means.std(ddof=1) / np.sqrt(blocks))
    return dict(Z=Z, Z_err=err, block_means=means, nu=mc.area_fraction, N=lat.N, Lx=lat.Lx, Ly=lat.Ly, ell=float(ell),
                chains=mc.chains_done, lifts=mc.lifts, cpu_seconds=time.process_time() - t0, seed=int(seed),
                min_distance=float(min_distance(mc.pos, mc.box)) if lat.N <= 5000 else float("nan"))
