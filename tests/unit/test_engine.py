"""Physics and robustness of the event-driven engine."""
import numpy as np
import pytest
from scipy import stats

from granular.engine import Boundaries, HardDiskSystem, SimulationError, min_pair_distance
from granular.engine.initial import NU_C, fill_box, thermal_velocities, triangular
from granular.engine import kernels as K
from granular.engine.rng import draw_uniform, seed_state


def periodic_system(nu, N, seed=1, r=1.0, tc=0.0, T=1.0):
    lat = triangular(N, nu)
    v = thermal_velocities(lat.N, T, np.random.default_rng(seed))
    return HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, r=r, tc=tc, seed=seed)


def test_elastic_periodic_conserves_energy_and_momentum():
    s = periodic_system(0.6, 1000)
    E0 = s.kinetic_energy()
    s.advance_collisions(200 * s.N)
    assert s.pair_collisions >= 200 * s.N
    assert abs(s.kinetic_energy() - E0) / E0 < 1e-10
    # momentum is conserved up to round-off of O(N) additions of O(1) numbers
    assert abs(s.vx.sum()) < 1e-10 and abs(s.vy.sum()) < 1e-10
    assert min_pair_distance(s) > 1.0 - 1e-10


def test_velocities_relax_to_maxwell():
    lat = triangular(1000, 0.3)
    rng = np.random.default_rng(3)
    phi = rng.uniform(0, 2 * np.pi, lat.N)
    v = np.column_stack((np.cos(phi), np.sin(phi)))  # every speed equal: far from Maxwell
    v -= v.mean(axis=0)
    s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly)
    T = s.temperature()
    s.advance_collisions(30 * s.N)
    comps = np.concatenate((s.vx, s.vy)) / np.sqrt(T)
    assert stats.kstest(comps, "norm").pvalue > 1e-3
    assert abs(stats.kurtosis(comps)) < 0.2


@pytest.mark.parametrize("nu", [0.905])
def test_no_overlap_near_close_packing(nu):
    s = periodic_system(nu, 600)
    s.advance_collisions(300 * s.N)
    assert np.isfinite(s.x).all() and np.isfinite(s.vx).all()
    assert min_pair_distance(s) > 1.0 - 1e-9
    E = s.kinetic_energy()
    assert abs(E - s.N * 1.0) / (s.N * 1.0) < 1e-9


def test_no_overlap_or_escape_dense_with_walls_and_gravity():
    lat = triangular(600, 0.9, walls_along="y")
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(5))
    b = Boundaries(y_low="thermal", y_high="thermal", T_y_low=3.0, T_y_high=1.0)
    s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, b, g=2.0, r=0.99)
    s.advance_collisions(100 * s.N)
    assert min_pair_distance(s) > 1.0 - 1e-9
    assert s.y.min() >= 0.5 - 1e-9 and s.y.max() <= s.Ly - 0.5 + 1e-9


def test_gravity_conserves_total_energy_with_elastic_walls():
    lat = triangular(400, 0.3, walls_along="y")
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(2))
    b = Boundaries(y_low="elastic", y_high="elastic")
    g = 0.05
    s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, b, g=g)
    E0 = s.kinetic_energy() + g * s.y.sum()
    s.advance_collisions(200 * s.N)
    E1 = s.kinetic_energy() + g * s.y.sum()
    assert abs(E1 - E0) / E0 < 1e-10
    assert s.y.min() >= 0.5 - 1e-9


def test_isothermal_atmosphere_is_barometric():
    # dilute elastic gas under gravity: n(y) ~ exp(-g y / T) up to excluded-volume corrections
    # dilute enough (nu < 0.02 even at the floor) for the ideal-gas law to hold to about 2 %
    # 200 disks (not 40): with 40 the fitted decay length scattered by 7% from seed to seed (one seed
    # 15% off), so the 6% test was decided by the trajectory's luck; 200 scatter by 2%
    Lx, Ly, N, g = 400.0, 100.0, 200, 0.02
    pos = fill_box(N, Lx, Ly, spacing=1.5)
    v = thermal_velocities(N, 1.0, np.random.default_rng(4))
    s = HardDiskSystem(pos, v, Lx, Ly, Boundaries(y_low="elastic", y_high="elastic"), g=g)
    # a few collisions per particle and several crossing times relax the profile; the temperature of
    # a few disks fluctuates by ~15 % from instant to instant, so it is averaged over the samples too
    s.advance_by(1000.0)
    ys = []
    Ts = []
    for _ in range(600):
        s.advance_by(2.0)
        ys.append(s.y.copy())
        Ts.append(s.temperature())
    ys = np.concatenate(ys)
    T = float(np.mean(Ts))
    # maximum-likelihood decay length of a truncated exponential on [0.5, Ly - 0.5]
    lam_md = np.mean(ys - 0.5)
    height = Ly - 1.0
    lam_grid = np.linspace(5, 200, 40001)
    mean_trunc = lam_grid - height / np.expm1(height / lam_grid)
    lam_fit = lam_grid[np.argmin(abs(mean_trunc - lam_md))]
    assert lam_fit == pytest.approx(T / g, rel=0.06)


def test_thermal_wall_rayleigh_sampler():
    s = seed_state(11)
    u = draw_uniform(s, 200000)
    Tw = 2.0
    vn = np.sqrt(-2.0 * Tw * np.log(u))
    # flux-weighted Maxwellian: p(v) = v / Tw exp(-v^2 / 2 Tw) (Rayleigh with scale sqrt(Tw))
    assert stats.kstest(vn, "rayleigh", args=(0, np.sqrt(Tw))).pvalue > 1e-3
    # emitted energy per particle, normal part: <v^2>/2 = Tw (a half-Gaussian would give Tw/2)
    assert np.mean(vn ** 2) / 2 == pytest.approx(Tw, rel=0.01)


def test_thermal_walls_thermalise_gas_and_no_net_flux_in_equilibrium():
    Tw = 2.0
    lat = triangular(300, 0.1, walls_along="y")
    v = thermal_velocities(lat.N, 0.5, np.random.default_rng(8))
    b = Boundaries(y_low="thermal", y_high="thermal", T_y_low=Tw, T_y_high=Tw)
    s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, b, seed=8)
    s.advance_by(400.0)
    Ts, e_per_hit = [], []
    e0 = s.wall_energy(2) + s.wall_energy(3)
    w0 = s.counters()["wall_events"]
    for _ in range(200):
        s.advance_by(2.0)
        Ts.append(s.temperature())
    de = s.wall_energy(2) + s.wall_energy(3) - e0
    hits = s.counters()["wall_events"] - w0
    assert np.mean(Ts) == pytest.approx(Tw, rel=0.03)
    # net energy per wall collision vanishes at equilibrium (scale: Tw per collision)
    assert abs(de / hits) < 0.03 * Tw


def test_tangential_resampling_also_thermalises():
    Tw = 1.5
    lat = triangular(400, 0.05, walls_along="y")
    v = thermal_velocities(lat.N, 0.3, np.random.default_rng(9))
    b = Boundaries(y_low="thermal", y_high="thermal", T_y_low=Tw, T_y_high=Tw, resample_tangential=True)
    s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, b, seed=9)
    s.advance_by(300.0)
    Ts = []
    for _ in range(400):
        s.advance_by(3.0)
        Ts.append(s.kinetic_energy() / s.N)  # the walls' rest frame is the reference
    blocks = np.array(Ts).reshape(10, -1).mean(axis=1)
    err = blocks.std(ddof=1) / np.sqrt(len(blocks))
    assert abs(np.mean(Ts) - Tw) < 4 * err + 0.01 * Tw


def test_same_seed_same_bits_and_different_seed_differs():
    def run(seed):
        lat = triangular(300, 0.5, walls_along="y")
        v = thermal_velocities(lat.N, 1.0, np.random.default_rng(seed))
        b = Boundaries(y_low="thermal", y_high="elastic", T_y_low=2.0)
        s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, b, g=0.1, r=0.95, seed=seed)
        s.advance_collisions(50 * s.N)
        s.advance_by(1.0)
        return np.concatenate((s.x, s.y, s.vx, s.vy, s.acc))
    a, b = run(7), run(7)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, run(8))


def test_huge_page_block_changes_no_bit(monkeypatch):
    # the arrays in one block (the default above 4 MB, forced here at any size) against separate
    # arrays: the same walls, gravity and renumberings, the same bits; a checkpoint resumes into a block
    from granular.engine import system as S

    monkeypatch.setattr(S, "REORDER_EVERY", 20)

    def run(min_bytes):
        monkeypatch.setattr(S, "ARENA_MIN_BYTES", min_bytes)
        lat = triangular(400, 0.6, walls_along="y")
        v = thermal_velocities(lat.N, 1.0, np.random.default_rng(4))
        b = Boundaries(y_low="thermal", y_high="elastic", T_y_low=2.0)
        s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, b, g=0.05, r=0.97, seed=4)
        s.advance_collisions(30 * s.N)
        s = HardDiskSystem.from_state_dict(s.state_dict(), s.Lx, s.Ly, s.boundaries, s.g, s.r, s.tc, s.seed)
        s.advance_collisions(30 * s.N)
        return s

    packed, loose = run(1), run(0)
    assert packed._arena is not None and loose._arena is None
    assert packed.ctr[K.C_LAST_REORDER] > 30 * packed.N  # renumbered after the resume: repacked
    start = np.frombuffer(packed._arena, np.uint8).ctypes.data
    for name in ("kin", "evr", "nl", "tree_t", "cell_list", "ctr"):
        a = getattr(packed, name)
        assert start <= a.ctypes.data < start + len(packed._arena), name  # in the block
        assert a.flags.c_contiguous and a.ctypes.data % 64 == 0, name
        assert np.array_equal(a, getattr(loose, name)), name
    assert packed.time == loose.time and np.array_equal(packed.acc, loose.acc)


def test_look_ahead_changes_no_bit(monkeypatch):
    # the event loop's look-ahead (taking the popped pair out of the tree, finding the next event,
    # prefetching its rows; by default only above a fraction of the last-level cache) forced on and
    # off at a small size: periodic disks, walls with gravity, the TC model and a resume, and a
    # start full of exactly simultaneous events
    from granular.engine import system as S

    monkeypatch.setattr(S, "REORDER_EVERY", 20)

    def run(min_bytes):
        monkeypatch.setattr(S, "LOOKAHEAD_MIN_BYTES", min_bytes)
        p = periodic_system(0.75, 600, r=1.0, seed=5)
        p.advance_collisions(40 * p.N)
        lat = triangular(400, 0.5, walls_along="y")
        v = thermal_velocities(lat.N, 1.0, np.random.default_rng(6))
        b = Boundaries(y_low="thermal", y_high="elastic", T_y_low=1.0)
        w = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, b, g=0.05, r=0.9, tc=1e-3, seed=6)
        w.advance_collisions(20 * w.N)
        w = HardDiskSystem.from_state_dict(w.state_dict(), w.Lx, w.Ly, w.boundaries, w.g, w.r, w.tc, w.seed)
        w.advance_collisions(20 * w.N)
        # exactly simultaneous events: positions and velocities are binary fractions on a square
        # grid, so many event times are equal and the lowest-index order decides every pop
        xs, ys = np.meshgrid(np.arange(12) * 2.0 + 0.5, np.arange(12) * 2.0 + 0.5)
        v = np.random.default_rng(7).choice([-1.0, -0.5, 0.0, 0.5, 1.0], size=(144, 2))
        tie = HardDiskSystem(np.column_stack([xs.ravel(), ys.ravel()]), v, 24.0, 24.0, seed=7)
        tie.advance_collisions(200 * tie.N)
        return p, w, tie

    on, off = run(0), run(np.inf)
    for a, b in zip(on, off):
        assert a.prm[K.P_LOOKAHEAD] == 1.0 and b.prm[K.P_LOOKAHEAD] == 0.0
        assert a.ctr[K.C_PAIR] == b.ctr[K.C_PAIR] and a.ctr[K.C_EVENTS] == b.ctr[K.C_EVENTS]
        assert np.array_equal(a.kin, b.kin) and np.array_equal(a.acc, b.acc) and a.time == b.time
        assert np.array_equal(a.ev_t, b.ev_t)


def test_look_ahead_is_on_only_above_a_fraction_of_the_cache(monkeypatch):
    from granular.engine import system as S

    monkeypatch.setattr(S, "last_level_cache_bytes", lambda: 600 * 1000 / S.LOOKAHEAD_CACHE_FRACTION)
    small, large = periodic_system(0.7, 1000), periodic_system(0.7, 4000)
    assert large.nbytes() > 600 * 1000 > small.nbytes()
    assert small.prm[K.P_LOOKAHEAD] == 0.0 and large.prm[K.P_LOOKAHEAD] == 1.0


def test_last_level_cache_is_read_from_the_system_description(tmp_path):
    from granular.engine import cache

    for name, kind, level, size in (("index0", "Data", 1, "32K"), ("index1", "Instruction", 1, "32K"),
                                    ("index2", "Unified", 2, "512K"), ("index3", "Unified", 3, "16384K"),
                                    ("index4", "Instruction", 4, "64M")):
        d = tmp_path / name
        d.mkdir()
        (d / "type").write_text(kind + "\n")
        (d / "level").write_text(f"{level}\n")
        (d / "size").write_text(size + "\n")
    assert cache.last_level_cache_bytes(str(tmp_path)) == 16 << 20  # an instruction cache does not count
    assert cache.last_level_cache_bytes(str(tmp_path / "missing")) == cache.FALLBACK_BYTES
    assert cache._size_bytes("1M") == 1 << 20 and cache._size_bytes("4096") == 4096


def _mapping_fields(address):
    """The /proc/self/smaps fields of the mapping holding ``address`` (Linux only)."""
    fields, inside = {}, False
    with open("/proc/self/smaps") as f:
        for line in f:
            head = line.split()[0]
            if "-" in head and not head.endswith(":"):
                lo, hi = (int(h, 16) for h in head.split("-"))
                if inside:
                    break
                inside = lo <= address < hi
            elif inside:
                name, _, value = line.partition(":")
                fields[name] = value.strip()
    return fields


def test_huge_page_block_may_get_huge_pages():
    # the block must be private memory: an anonymous *shared* mapping is shmem, whose huge pages a
    # separate kernel switch (shmem_enabled, often "never") governs, so the advice was silently ignored
    import os

    from granular.engine import system as S

    thp = "/sys/kernel/mm/transparent_hugepage/enabled"
    if not (os.path.exists("/proc/self/smaps") and os.path.exists(thp)) or "[never]" in open(thp).read():
        pytest.skip("no transparent huge pages on this system")
    lat = triangular(20000, 0.6)  # about 5 MB of kernel arrays: above ARENA_MIN_BYTES
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(4))
    s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, seed=4)
    assert s._arena is not None and len(s._arena) >= S.ARENA_MIN_BYTES
    fields = _mapping_fields(s.kin.ctypes.data)
    assert "hg" in fields["VmFlags"].split()  # advised MADV_HUGEPAGE
    if "THPeligible" in fields:
        assert fields["THPeligible"] == "1", fields
    assert fields["Anonymous"] != "0 kB", fields  # private anonymous pages; shmem's are not counted here


def test_prefetch_is_emitted_and_changes_no_value():
    # the event loop's cache hint: the compiled code must hold the prefetch instruction (else the
    # speed it buys is gone without a sign), and reading through it gives the plain values
    import numba as nb
    from granular.engine.prefetch import prefetch

    @nb.njit
    def read(a, b, i):
        prefetch(a, i)
        prefetch(b, i)
        return a[i] + b[i, 1]

    a = np.arange(10.0)
    b = np.arange(30.0).reshape(10, 3)
    assert read(a, b, np.int32(4)) == 4.0 + 13.0
    assert "@llvm.prefetch" in read.inspect_llvm(read.signatures[0])
    with pytest.raises(nb.core.errors.TypingError):
        nb.njit(lambda c: prefetch(c, 0))(np.zeros((2, 2, 2)))


def test_state_dict_roundtrip_is_bit_identical(monkeypatch):
    # a renumbering (every 40 collisions per particle here) falls in the resumed span: the resumed
    # run renumbers where the uninterrupted one does
    from granular.engine import system as S

    monkeypatch.setattr(S, "REORDER_EVERY", 40)
    s1 = periodic_system(0.7, 400, r=0.99)
    s1.advance_collisions(20 * s1.N)
    d = s1.state_dict()
    assert sorted(d) == sorted(S.CHECKPOINT_KEYS)
    s2 = HardDiskSystem.from_state_dict(d, s1.Lx, s1.Ly, s1.boundaries, s1.g, s1.r, s1.tc, s1.seed)
    s1.advance_collisions(30 * s1.N)
    s2.advance_collisions(30 * s2.N)
    assert s1.ctr[K.C_LAST_REORDER] > 20 * s1.N
    assert np.array_equal(s1.kin, s2.kin) and np.array_equal(s1.acc, s2.acc) and np.array_equal(s1.rng, s2.rng)
    assert s1.time == s2.time


def test_a_checkpoint_of_another_layout_is_refused():
    # a key missing or unknown (another engine's layout), or an array that does not fit the box or
    # the parameters given: ValueError naming it, before any state is built
    s = periodic_system(0.7, 200)
    s.advance_collisions(5 * s.N)
    args = (s.Lx, s.Ly, s.boundaries, s.g, s.r, s.tc, s.seed)
    d = s.state_dict()
    with pytest.raises(ValueError, match="layout.*no kin"):
        HardDiskSystem.from_state_dict({k: v for k, v in d.items() if k != "kin"}, *args)
    with pytest.raises(ValueError, match="layout.*unknown round_shell"):
        HardDiskSystem.from_state_dict(dict(d, round_shell=np.array(True)), *args)
    with pytest.raises(ValueError, match="cell_n"):  # another box: another grid
        HardDiskSystem.from_state_dict(d, s.Lx + 3.0, *args[1:])
    with pytest.raises(ValueError, match="tlast"):  # written without the TC model
        HardDiskSystem.from_state_dict(d, *args[:5], 1e-3, s.seed)
    with pytest.raises(ValueError, match="evr: int64"):
        HardDiskSystem.from_state_dict(dict(d, evr=d["evr"].astype(np.int64)), *args)
    with pytest.raises(ValueError, match="kin"):
        HardDiskSystem.from_state_dict(dict(d, kin=d["kin"][:, :4]), *args)


def test_event_tree_finds_the_earliest_event_and_the_lowest_index_among_ties():
    """8-ary tree against a brute-force minimum over the leaves: random earlier and later times,
    many equal times (pair partners share one), sizes with one to four levels above the leaves."""
    from collections import namedtuple

    import numba as nb

    Tree = namedtuple("Tree", ("tree_t", "tree_off", "P"))

    @nb.njit
    def set_and_find(tr, p, t):
        K.tree_set(tr, p, t)
        return K.tree_first(tr, tr.tree_t[0])

    rng = np.random.default_rng(5)
    for n in (1, 2, 8, 9, 64, 65, 1000, 4097):
        off, size = K.tree_layout(n)
        assert np.all(off % 8 == 0) and off[-1] == 0 and size >= n + off[0]
        tr = Tree(np.full(size, np.inf), off, int(off[0]))
        leaves = np.full(n, np.inf)
        # every leaf set ~20 times in the small trees; the deepest one sampled (a brute-force minimum
        # over 4097 leaves per step is what costs)
        for step in range(min(20 * n + 50, 5000)):
            p = int(rng.integers(n))
            t = float(rng.integers(0, 30)) if rng.random() < 0.5 else float(rng.random() * 30)
            leaves[p] = t
            first = set_and_find(tr, p, t)
            assert tr.tree_t[0] == leaves.min()
            if np.isfinite(leaves.min()):
                assert first == int(np.flatnonzero(leaves == leaves.min())[0])
        built = np.full(size, np.inf)
        built[off[0]:off[0] + n] = leaves
        K.tree_fill(built, off, n)
        assert np.array_equal(built, tr.tree_t)  # every node, not only the root


def test_round_exit_time_is_the_root_on_the_circle():
    # straight motion from inside a circle of radius s leaves it where |p + v t| = s, both for motion
    # towards the rim (b > 0) and away from it (b < 0); outside (round-off at the rim): now
    import numba as nb

    exit_time = nb.njit(lambda px, py, vx, vy, s: K.round_exit(px, py, vx, vy, s))
    rng = np.random.default_rng(8)
    for _ in range(2000):
        s = rng.uniform(0.05, 1.0)
        r, a = s * np.sqrt(rng.random()), rng.uniform(0, 2 * np.pi)
        px, py = r * np.cos(a), r * np.sin(a)
        vx, vy = rng.normal(size=2) * 10.0 ** rng.uniform(-3, 3)
        t = exit_time(px, py, vx, vy, s)
        assert t >= 0 and np.hypot(px + vx * t, py + vy * t) == pytest.approx(s, rel=1e-9, abs=1e-12)
        # and it has not left before: halfway there it is still inside
        assert np.hypot(px + vx * t / 2, py + vy * t / 2) < s
    assert exit_time(0.3, 0.0, -1.0, 0.0, 0.2) == 0.0
    assert exit_time(0.0, 0.0, 0.0, 0.0, 0.2) == np.inf


def test_pair_time_is_the_first_touch_and_says_when_disks_miss():
    # two unit disks at offset d with relative velocity dv touch first where |d + dv t| = 1, which
    # brute force finds on a fine grid of times; they miss when they recede or pass more than one
    # diameter apart (m <= 0), and a pair overlapping by round-off that approaches touches now
    import numba as nb

    flat = nb.njit(lambda dx, dy, dvx, dvy: K.pair_time_flat(dx, dy, dvx, dvy))
    rng = np.random.default_rng(9)
    ts = np.linspace(0.0, 20.0, 200001)
    hits = misses = 0
    for _ in range(400):
        r, a = rng.uniform(1.0, 4.0), rng.uniform(0, 2 * np.pi)
        dx, dy = r * np.cos(a), r * np.sin(a)
        dvx, dvy = rng.normal(size=2)
        dt, m = flat(dx, dy, dvx, dvy)
        dist = np.hypot(dx + dvx * ts, dy + dvy * ts)
        inside = np.nonzero(dist < 1.0)[0]
        if m > 0:
            hits += 1
            # it touches at dt, and not before: on the grid the first time inside is just after
            assert np.hypot(dx + dvx * dt, dy + dvy * dt) == pytest.approx(1.0, rel=1e-9)
            assert inside.size == 0 or ts[inside[0]] >= dt - 1e-12
            assert inside.size == 0 or ts[inside[0]] - dt < 2 * (ts[1] - ts[0]) * (1 + 1 / max(np.hypot(dvx, dvy), 1e-3))
        else:
            misses += 1
            assert inside.size == 0  # receding, or passing wide: never closer than one diameter
    assert hits > 50 and misses > 50
    # head on from 3 apart at closing speed 2: touch after 1; receding: no touch
    dt, m = flat(3.0, 0.0, -2.0, 0.0)
    assert m > 0 and dt == pytest.approx(1.0, rel=1e-15)
    assert flat(3.0, 0.0, 2.0, 0.0)[1] <= 0
    # tangent motion (b = 0) never counts, even overlapping; an overlap that approaches touches now
    assert flat(0.999, 0.0, 0.0, 1.0)[1] <= 0
    dt, m = flat(0.999, 0.0, -1.0, 0.0)
    assert m > 0 and dt == 0.0


@pytest.mark.parametrize("nu", [0.70, 0.85])
def test_round_shells_keep_exact_lists(nu):
    # straight flights: the lists hold exactly the pairs with |c_i - c_j| < 1 + s_i + s_j and no disk
    # leaves its disk-shaped shell, in a fluid whose history shells widen (nu = 0.70) and in a solid
    lat = triangular(500, nu)
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(9))
    s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, seed=9)
    assert s.shell_k == 1.0
    for _ in range(4):
        s.advance_collisions(40 * s.N)
        missing, extra, asym, beyond = _list_errors(s)
        assert missing == 0 and extra == 0 and asym == 0 and beyond <= 1e-9
    assert min_pair_distance(s) > 1.0 - 1e-9


def _shell_rules_system(monkeypatch, history, nu, N, seed, density=True):
    """``periodic_system`` with or without the rebuild-history shells (without: the widest history
    shell at the base width, so the history never widens a shell) and with or without the density
    rule (without: a list target of 0, so the rule gives the base shell wherever a particle has
    neighbours)."""
    from granular.engine import system as S

    with monkeypatch.context() as m:
        if not history:
            m.setattr(S, "SHELL_HISTORY_MAX", 0.0)
        if not density:
            m.setattr(S, "SHELL_LIST_TARGET", 0.0)
        return periodic_system(nu, N, seed=seed)


def _fluid_rebuilds(s):
    """Shell-exit rebuilds per pair collision of s over 2 x 40 collisions per particle, after 40 of
    warm-up; the lists are checked exact after each half."""
    s.advance_collisions(40 * s.N)
    k0 = s.counters()["list_rebuilds"]
    c0 = s.pair_collisions
    for _ in range(2):
        s.advance_collisions(40 * s.N)
        missing, extra, asym, beyond = _list_errors(s)
        assert missing == 0 and extra == 0 and asym == 0
        assert beyond <= 1e-9
    assert min_pair_distance(s) > 1.0 - 1e-9
    return (s.counters()["list_rebuilds"] - k0) / (s.pair_collisions - c0)


def test_shells_widen_in_a_fluid_by_density_and_by_history_and_keep_lists_exact(monkeypatch):
    # nu = 0.70 fluid, the four combinations of the two rules. With the density rule off, particles
    # leave a base shell every few collisions, so the rebuild history widens their shells in steps
    # of 1.25x (up to the widest history shell), which cuts the rebuilds to about a quarter. The
    # density rule sizes each shell for SHELL_LIST_TARGET (8) list neighbours, at this density
    # about 1.7x the base shell: alone it cuts the rebuilds to about 0.3 of the base shell's, and the
    # history widens the shells of the most mobile particles further, so the two together rebuild
    # less than either alone. The lists stay exact in every case
    rebuilds, widths = {}, {}
    for density, history in ((False, False), (False, True), (True, False), (True, True)):
        s = _shell_rules_system(monkeypatch, history, 0.70, 400, 3, density=density)
        rebuilds[density, history] = _fluid_rebuilds(s)
        widths[density, history] = (s.sh.copy(), s.prm[K.P_HIST_SHELL_MAX])
    step = 1.25 * s.shell - 1e-12
    neither, history_only, density_only = widths[False, False], widths[False, True], widths[True, False]
    assert np.all(neither[0] == s.shell) and neither[1] == s.shell
    assert np.mean(history_only[0] >= step) > 0.9 and history_only[0].max() <= history_only[1] + 1e-12
    assert np.all(density_only[0] >= step)
    assert rebuilds[False, True] < 0.5 * rebuilds[False, False]
    assert rebuilds[True, False] < 0.5 * rebuilds[False, False]
    assert rebuilds[True, True] < min(rebuilds[True, False], rebuilds[False, True])


def test_a_solid_never_leaves_its_shells_and_its_lists_hold_the_six_neighbours(monkeypatch):
    # nu = 0.90 solid: a particle rattles in its cage and never leaves its shell, so there is no
    # shell-exit rebuild and the history gives no shell a reason to widen: the trajectory is the
    # one without history shells, bit for bit. The density rule's shells are wider than the base
    # one, yet every list holds just the six lattice neighbours: the next ring lies sqrt(3)
    # lattice spacings away, beyond the list radius
    def run(on):
        s = _shell_rules_system(monkeypatch, on, 0.90, 600, 4)
        s.advance_collisions(250 * s.N)
        return s
    a, b = run(False), run(True)
    assert b.prm[K.P_HIST_SHELL_MAX] > b.shell and a.prm[K.P_HIST_SHELL_MAX] == a.shell
    for s in (a, b):
        assert s.counters()["list_rebuilds"] == 0
        assert np.all(s.evr[:, K.R_NL_N] == 6)
        assert np.mean(s.sh > s.shell) > 0.9
    assert np.array_equal(a.x, b.x) and np.array_equal(a.vy, b.vy)


def test_tc_model_off_and_on_agree_without_collapse():
    # dilute, weakly inelastic: no collapse, so a small t_c changes (almost) nothing
    rates = []
    for tc in (0.0, 1e-3):
        s = periodic_system(0.3, 800, r=0.98, tc=tc, seed=4)
        E0 = s.kinetic_energy()
        s.advance_collisions(20 * s.N)
        rates.append((E0 - s.kinetic_energy()) / E0)
        if tc > 0:
            frac = s.counters()["tc_elastic_collisions"] / s.pair_collisions
            assert frac < 0.01
    assert rates[1] == pytest.approx(rates[0], rel=0.03)


def test_tc_model_counts_elastic_collisions_when_tc_is_large():
    s = periodic_system(0.8, 400, r=0.9, tc=1e3)
    E0 = s.kinetic_energy()
    s.advance_collisions(5 * s.N)
    # every pair has collided within t_c after its first collision: almost all elastic
    assert s.counters()["tc_elastic_collisions"] > 0.8 * s.pair_collisions
    assert s.kinetic_energy() > 0.5 * E0


@pytest.mark.parametrize("kwargs, word", [
    (dict(r=0.0), "r="), (dict(r=1.2), "r="), (dict(g=-1.0), "g="), (dict(tc=-1.0), "tc="),
])
def test_bad_parameters_are_named(kwargs, word):
    lat = triangular(100, 0.5)
    v = np.zeros_like(lat.positions)
    with pytest.raises(ValueError, match=word):
        HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, **kwargs)


def test_overlapping_start_and_tiny_box_rejected():
    pos = np.array([[1.0, 1.0], [1.5, 1.0], [3.0, 3.0]])
    with pytest.raises(ValueError, match="overlap"):
        HardDiskSystem(pos, np.zeros_like(pos), 5.0, 5.0)
    with pytest.raises(ValueError, match="Lx"):
        HardDiskSystem(pos[:1], np.zeros((1, 2)), 2.0, 5.0)
    with pytest.raises(ValueError, match="gravity|g > 0"):
        HardDiskSystem(pos[:1], np.zeros((1, 2)), 5.0, 5.0, g=1.0)
    with pytest.raises(ValueError, match="nu="):
        triangular(100, NU_C)


def test_time_rebasing_keeps_absolute_time():
    s = periodic_system(0.5, 200)
    for _ in range(50):
        s.advance_by(0.1)
    assert s.time == pytest.approx(5.0, rel=1e-12)
    assert np.all(s.tl == 0.0)


def test_simulation_error_is_raised_on_corrupt_state():
    s = periodic_system(0.5, 200)
    s.tree_t[0] = np.nan  # the root: the next event the loop would take
    with pytest.raises(SimulationError):
        s.advance_by(1.0)


def test_virial_equals_wall_pressure_in_one_box():
    """Virial theorem along x in a box with elastic walls: P_wall (Lx - 1) Ly = N T_xx + W_xx / t.

    The walls' pressure and the collisional virial are independent measurements of the
    same momentum balance (the identity is exact in the long-time limit). Over 2000 collisions
    per particle the ratio's seed-to-seed scatter is 5e-4 (24 seeds, with no mean offset beyond
    1e-4 in either of two engines); at a quarter of that length it was 1.0-1.5e-3, too close to the
    bound for one seed.
    """
    lat = triangular(500, 0.5, 1.0, walls_along="x")
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(3))
    s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, Boundaries(x_low="elastic", x_high="elastic"),
                       moments=True)
    s.advance_collisions(20 * s.N)
    W0, I0, t0 = s.virial()[0], s.wall_impulse(0) + s.wall_impulse(1), s.time
    txx = []
    for _ in range(400):
        s.advance_collisions(5 * s.N)
        txx.append(np.mean(s.vx ** 2))
    t = s.time - t0
    p_wall = 0.5 * (s.wall_impulse(0) + s.wall_impulse(1) - I0) / (t * s.Ly)
    p_virial = (s.N * np.mean(txx) + (s.virial()[0] - W0) / t) / ((s.Lx - 1.0) * s.Ly)
    assert abs(p_virial / p_wall - 1.0) < 2e-3


def test_moments_are_off_unless_asked_and_need_straight_flights():
    s = periodic_system(0.5, 100)
    with pytest.raises(RuntimeError, match="moments"):
        s.virial()
    lat = triangular(100, 0.3, 1.0, walls_along="y")
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(1))
    with pytest.raises(ValueError, match="moments"):
        HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, Boundaries(y_low="elastic", y_high="elastic"),
                       g=1.0, moments=True)


def test_moments_do_not_change_the_trajectory():
    """The moment accumulators only read the collision: same seed, same bits with and without them."""
    lat = triangular(400, 0.7)
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(5))
    a = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly)
    b = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, moments=True)
    for s in (a, b):
        s.advance_collisions(30 * s.N)
        s.advance_by(1.0)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.vy, b.vy)
    assert a.time == b.time


def test_walls_and_moments_are_switches_of_one_compiled_loop():
    """Systems that differ only in the walls' kinds, the tangential resampling or the moments share
    one compiled event loop (one compilation each for the scenes, docs/engine.md); gravity and the TC
    model each have copies of their own."""
    lat = triangular(100, 0.5)
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(1))
    plain = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly)
    with_moments = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, moments=True)
    with_tc = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, r=0.9, tc=1e-3)
    assert plain._run is with_moments._run and plain._run is not with_tc._run
    col = triangular(100, 0.3, 1.0, walls_along="y")
    vc = thermal_velocities(col.N, 1.0, np.random.default_rng(1))
    walls = [HardDiskSystem(col.positions, vc, col.Lx, col.Ly, Boundaries(**b), g=0.05)
             for b in (dict(y_low="thermal", y_high="thermal"), dict(y_low="thermal", y_high="elastic"),
                       dict(y_low="elastic", y_high="elastic"),
                       dict(y_low="thermal", y_high="thermal", resample_tangential=True))]
    assert all(w._run is walls[0]._run for w in walls) and walls[0]._run is not plain._run
    assert [w.prm[K.P_WALL_KIND + 2] for w in walls] == [K.WALL_THERMAL, K.WALL_THERMAL, K.WALL_ELASTIC,
                                                          K.WALL_THERMAL]
    assert [w.prm[K.P_RESAMPLE] for w in walls] == [0.0, 0.0, 0.0, 1.0]


def _list_errors(s):
    """Pairs the lists must hold but miss, pairs they hold but need not, asymmetric entries, and the
    largest excursion of a particle beyond its shell (the disk of radius s_i or the square of
    half-width s_i). A pair must be listed if its shells can bring it into contact: round shells
    |c_i - c_j| < 1 + s_i + s_j; square ones (under gravity) c_j - c_i within one diameter of the
    square of half-width s_i + s_j."""
    dx = s.cx0[:, None] - s.cx0[None, :]
    dy = s.cy0[:, None] - s.cy0[None, :]
    if s.boundaries.periodic_x:
        dx -= s.Lx * np.round(dx / s.Lx)
    if s.boundaries.periodic_y:
        dy -= s.Ly * np.round(dy / s.Ly)
    S = s.sh[:, None] + s.sh[None, :]
    if s.gravity_on:
        need = np.maximum(np.abs(dx) - S, 0.0) ** 2 + np.maximum(np.abs(dy) - S, 0.0) ** 2 < 1.0
    else:
        need = dx * dx + dy * dy < (1.0 + S) ** 2
    np.fill_diagonal(need, False)
    have = np.zeros_like(need)
    for i in range(s.N):
        have[i, s.nl[i, :s.nl_n[i]]] = True
    ex = s.x - s.cx0
    if s.boundaries.periodic_x:
        ex -= s.Lx * np.round(ex / s.Lx)
    ey = s.y - s.prm[K.P_FRAME_D] - s.cy0  # list centres are kept in the shell frame (settled: at local time 0)
    if s.boundaries.periodic_y:
        ey -= s.Ly * np.round(ey / s.Ly)
    out = (np.maximum(np.abs(ex), np.abs(ey)) if s.gravity_on else np.hypot(ex, ey)) - s.sh
    return int((need & ~have).sum()), int((have & ~need).sum()), int((have != have.T).sum()), float(out.max())


def test_per_particle_shells_keep_exact_lists_in_a_gas_over_a_cluster():
    # a dilute gas above a dense layer under gravity: the gas gets wide shells, the layer the base one
    Lx, Ly, N = 20.0, 80.0, 500
    pos = fill_box(N, Lx, Ly)
    v = thermal_velocities(N, 1.0, np.random.default_rng(5))
    b = Boundaries(x_low="periodic", x_high="periodic", y_low="thermal", y_high="elastic", T_y_low=1.0)
    s = HardDiskSystem(pos, v, Lx, Ly, b, g=0.3, r=0.95, seed=5)
    widths = []
    for _ in range(8):
        s.advance_collisions(15 * s.N)
        missing, extra, asym, beyond = _list_errors(s)
        assert missing == 0 and extra == 0 and asym == 0
        assert beyond <= 1e-9
        widths.append(s.sh.max())
    assert max(widths) > 3.0 * s.shell  # the test did exercise wide shells ...
    assert s.sh.min() == s.shell  # ... next to base ones
    assert min_pair_distance(s) > 1.0 - 1e-9


def _flying_layer(seed, comoving, lift=0.4):
    """A dense layer under a gas (thermal floor, elastic lid, gravity), thrown upwards as a whole:
    its collective motion is what a comoving shell frame follows."""
    Lx, Ly, N = 16.0, 60.0, 300
    pos = fill_box(N, Lx, Ly)
    v = thermal_velocities(N, 0.05, np.random.default_rng(seed))
    v[:, 1] += lift
    b = Boundaries(x_low="periodic", x_high="periodic", y_low="thermal", y_high="elastic", T_y_low=0.05)
    return HardDiskSystem(pos, v, Lx, Ly, b, g=0.01, r=0.95, seed=seed, comoving_shells=comoving)


def test_comoving_shells_keep_exact_lists_and_follow_the_layer(monkeypatch):
    # the frame takes the layer's velocity every half collision per particle; lists stay exact
    # (centres in the frame, excursions measured from the frame's offset), no pair overlaps, the frame
    # comes back to the box when it has moved by half its spare rows, and the layer's particles
    # leave their shells less often than without the frame
    import granular.engine.system as S

    monkeypatch.setattr(S, "FRAME_EVERY", 0.5)
    rebuilds = {}
    for comoving in (False, True):
        s = _flying_layer(21, comoving)
        offsets, velocities = [], []
        for _ in range(8):
            s.advance_collisions(8 * s.N)  # several chunks of the event loop per call
            missing, extra, asym, beyond = _list_errors(s)
            assert missing == 0 and extra == 0 and asym == 0 and beyond <= 1e-9
            offsets.append(s.prm[K.P_FRAME_D])
            velocities.append(s.prm[K.P_FRAME_W])
        assert min_pair_distance(s) > 1.0 - 1e-9
        rebuilds[comoving] = s.counters()["list_rebuilds"]
        if comoving:
            assert max(abs(w) for w in velocities) > 0.1  # the frame did move ...
            assert max(abs(d) for d in offsets) <= S.FRAME_ROWS * s.wy  # ... and its centres stayed on the grid
        else:
            assert offsets == [0.0] * 8 and velocities == [0.0] * 8
    assert rebuilds[True] < 0.9 * rebuilds[False]


def test_comoving_shells_find_the_same_collisions(monkeypatch):
    # shell events are not physical: from the same state, with and without the frame, the
    # trajectories agree up to round-off (the frame's updates settle every particle, which rounds
    # positions differently), while a collision missed or added would move disks by O(0.1)
    import granular.engine.system as S

    monkeypatch.setattr(S, "FRAME_EVERY", 0.5)
    runs = []
    for comoving in (False, True):
        s = _flying_layer(22, comoving)
        s.advance_collisions(3 * s.N)
        runs.append((s.positions_now.copy(), s.velocities_now.copy(), s.counters()))
    assert runs[1][2]["list_rebuilds"] < runs[0][2]["list_rebuilds"]
    dx = runs[1][0] - runs[0][0]
    dx[:, 0] -= 16.0 * np.round(dx[:, 0] / 16.0)
    assert np.abs(dx).max() < 1e-8 and np.abs(runs[1][1] - runs[0][1]).max() < 1e-8


def test_a_checkpoint_with_a_moving_shell_frame_resumes_bit_for_bit(monkeypatch):
    import granular.engine.system as S

    monkeypatch.setattr(S, "FRAME_EVERY", 0.5)
    s1 = _flying_layer(23, True)
    s1.advance_collisions(5 * s1.N)
    assert s1.prm[K.P_FRAME_W] != 0.0 and s1.prm[K.P_FRAME_D] != 0.0
    s2 = HardDiskSystem.from_state_dict(s1.state_dict(), s1.Lx, s1.Ly, s1.boundaries, s1.g, s1.r, s1.tc, s1.seed)
    assert s2.comoving_shells is True and s2.ncy == s1.ncy
    s1.advance_collisions(10 * s1.N)
    s2.advance_collisions(10 * s2.N)
    assert np.array_equal(s1.x, s2.x) and np.array_equal(s1.vy, s2.vy) and s1.time == s2.time


def test_comoving_shells_need_gravity():
    lat = triangular(100, 0.5)
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(1))
    with pytest.raises(ValueError, match="comoving_shells"):
        HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, comoving_shells=True)


def test_lists_stay_exact_across_renumbering_in_a_periodic_gas():
    # a dilute periodic gas: wide shells, particles past the periodic edge when the lists are rebuilt
    s = periodic_system(0.15, 400, seed=7)
    for _ in range(6):
        s.advance_collisions(110 * s.N)  # crosses a renumbering (every 200 collisions per particle) now and then
        missing, extra, asym, beyond = _list_errors(s)
        assert missing == 0 and extra == 0 and asym == 0
        assert beyond <= 1e-9
    assert s.sh.max() > 3.0 * s.shell
    assert min_pair_distance(s) > 1.0 - 1e-9

