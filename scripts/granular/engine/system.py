"""The simulation state (particles, box, boundaries, event calendar) and its integrator.

``HardDiskSystem`` owns every array the kernels touch; ``advance_by`` and
``advance_collisions`` run the event loop, then bring all particles to one
common time and shift the time origin there, so that stored times stay small
in long runs (``time`` accumulates the offsets). ``state_dict`` /
``from_state_dict`` give a checkpoint from which a resumed run is bit-identical.
"""
import mmap
from dataclasses import dataclass, field, replace

import numpy as np

from . import kernels as K
from .cache import last_level_cache_bytes
from .rng import seed_state

BOUNDARY_KINDS = ("periodic", "elastic", "thermal")
#: default half-width s of the shell a particle may move in before its neighbour list is rebuilt:
#: in straight flight the disk of radius s around its list centre (list radius 1 + 2 s), under
#: gravity the square of half-width s, whose parabolic exits need no quartic (lists: within one
#: diameter of the square of half-width 2 s; the cells are as wide as its circumscribed circle,
#: 1 + 2 sqrt(2) s)
SHELL_HALF_WIDTH = 0.2
#: at every rebuild a particle's shell is sized for about this many list neighbours from the
#: density of list centres around it (kernels.choose_shell), between the base width and the
#: widest shell whose list radius fits in two grid cells. In straight flight eight widens every
#: shell below close packing: a dense fluid (nu = 0.70) gets about 1.7x the base width, a crystal
#: (nu = 0.90) about 1.2x, whose lists still hold just the six nearest neighbours; under gravity
#: (square shells) every shell below nu = 0.82
SHELL_LIST_TARGET = 8.0
#: a particle whose shell lasted fewer than SHELL_HISTORY_FEW trajectory changes (a mobile
#: particle of a fluid) gets a 1.25x wider one at its next rebuild, up to SHELL_HISTORY_MAX (a
#: round shell: up to the same list radius), and one that lasted more than SHELL_HISTORY_MANY a
#: 1.25x narrower one, down to the base width (kernels.history_shell)
SHELL_HISTORY_FEW = 12.0
SHELL_HISTORY_MANY = 40.0
SHELL_HISTORY_MAX = 0.3
#: particles are renumbered in spatial (Morton) order at the start and after every this many
#: pair collisions per particle, so that neighbours stay close in memory
REORDER_EVERY = 200
#: the kernels' arrays share one memory block backed by 2 MB pages when they need at least this many
#: bytes together (``pack_state_arrays``); 0 turns it off
ARENA_MIN_BYTES = 4 << 20
#: the event loop looks one event ahead (kernels.P_LOOKAHEAD: it finds the next event while a collision
#: is computed and prefetches its rows) when the kernels' arrays need more than this many bytes; None:
#: LOOKAHEAD_CACHE_FRACTION of the processor's last-level cache (``cache.last_level_cache_bytes``).
#: Below it most rows are in cache already and the extra work costs about what it saves
#: (docs/engine.md, Memory; measured in studies/engine_look_ahead.md)
LOOKAHEAD_MIN_BYTES = None
#: the share of the last-level cache that the arrays must exceed for the look-ahead (LOOKAHEAD_MIN_BYTES None)
LOOKAHEAD_CACHE_FRACTION = 1.0 / 16.0
#: comoving shells (``HardDiskSystem.comoving_shells``): collisions per particle between two settings
#: of the shell frame's velocity, and the rows of cells the grid has beyond each wall in y, so that
#: list centres kept in a frame that has moved by up to FRAME_ROWS / 2 rows stay on the grid (the
#: frame is brought back to the box, every list rebuilt, when it has moved further)
FRAME_EVERY = 10.0
FRAME_ROWS = 8


def pack_state_arrays(obj, names, min_bytes=None):
    """Move the arrays ``obj.<name>`` into one memory block that the kernel may back with 2 MB pages.

    The event loop reads a few entries of some twenty particle arrays per event, at places that jump
    across the system; with 4 kB pages a large system's arrays span more pages than the processor's
    address-translation cache holds, and each miss costs a page-table walk. numpy asks for huge pages
    only for single arrays of 4 MB or more, which leaves the particle arrays of N < 5e5 (1.3 MB each at
    N = 1.6e5) on small pages. One block for all of them, aligned to 2 MB and advised MADV_HUGEPAGE,
    gets 2 MB pages. The block is a private mapping: an anonymous shared one is shared memory, whose
    huge pages the kernel grants only under a separate setting (``shmem_enabled``, often ``never``),
    and there the advice is ignored. Contents and layout of every array are unchanged (C-contiguous,
    64-byte aligned), so the dynamics are bit-identical. Where the system has no MADV_HUGEPAGE (or the
    kernel's transparent huge pages are off) the block is ordinary memory.
    Returns the block (None when the arrays are smaller than ``min_bytes``, default ARENA_MIN_BYTES).
    """
    min_bytes = ARENA_MIN_BYTES if min_bytes is None else min_bytes
    arrays = [(n, getattr(obj, n)) for n in names]
    sizes = [(a.nbytes + 63) // 64 * 64 for _, a in arrays]
    if min_bytes <= 0 or sum(sizes) < min_bytes:
        return None
    huge = 2 << 20
    if hasattr(mmap, "MAP_PRIVATE"):  # private, not shared memory (see above)
        block = mmap.mmap(-1, sum(sizes) + huge, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)
    else:  # Windows: no flags, and no huge-page advice either
        block = mmap.mmap(-1, sum(sizes) + huge)
    if hasattr(mmap, "MADV_HUGEPAGE"):
        try:
            block.madvise(mmap.MADV_HUGEPAGE)
        except OSError:  # a kernel without transparent huge pages: ordinary pages
            pass
    buf = np.frombuffer(block, dtype=np.uint8)
    off = (-buf.ctypes.data) % huge
    for (name, a), size in zip(arrays, sizes):
        view = buf[off:off + a.nbytes].view(a.dtype).reshape(a.shape)
        view[...] = a
        setattr(obj, name, view)
        off += size
    return block


def aligned_full(shape, value, dtype=np.float64, align=64):
    """An array of ``shape`` set to ``value`` whose data start on an ``align``-byte boundary (the
    event tree's 8 children of a node, and each disk's row of kinematics, then fill one cache line)."""
    itemsize = np.dtype(dtype).itemsize
    size = int(np.prod(shape))
    raw = np.empty(size + align // itemsize, dtype=dtype)
    skip = (-raw.ctypes.data % align) // itemsize
    a = raw[skip:skip + size].reshape(shape)
    a[...] = value
    return a


def _column(table, k, doc):
    """A view of column k of the array attribute ``table``; assigning to it writes the column."""
    def get(self):
        return getattr(self, table)[:, k]

    def put(self, value):
        getattr(self, table)[:, k] = value
    return property(get, put, doc=doc)


class SimulationError(RuntimeError):
    """The event loop detected an impossible state (NaN, time reversal, overfull cell)."""


class InelasticCollapseError(SimulationError):
    """Simulated time stalls: a few disks collide infinitely often in a finite time (r too low
    for the density without the TC model). The message names r and suggests the TC model."""


#: the event loop runs in chunks of this many pair collisions per particle (at least
#: CHUNK_MIN): between chunks the integrator checks that simulated time still advances and
#: calls ``chunk_callback(time)`` (progress). The kernel resumes from the same state, so chunking
#: does not change a single event.
CHUNK_PER_PARTICLE = 1.0
CHUNK_MIN = 1000
#: a chunk whose collision rate exceeds the run's mean rate so far by this factor is inelastic
#: collapse: the rate diverges there (time stalls), while heating, cooling or clustering change
#: it by far less (a cooling gas at r = 0.3 stays within 20x of its mean until it collapses)
COLLAPSE_RATE_FACTOR = 1e4


@dataclass(frozen=True)
class Boundaries:
    """Boundary condition per side; a periodic direction has 'periodic' on both of its sides.

    Temperatures are used only by thermal walls. ``resample_tangential``: a thermal
    wall also redraws the tangential velocity from a Gaussian of variance T_w
    (the paper keeps it).
    """
    x_low: str = "periodic"
    x_high: str = "periodic"
    y_low: str = "periodic"
    y_high: str = "periodic"
    T_x_low: float = 1.0
    T_x_high: float = 1.0
    T_y_low: float = 1.0
    T_y_high: float = 1.0
    resample_tangential: bool = False

    def __post_init__(self):
        for side in ("x_low", "x_high", "y_low", "y_high"):
            kind = getattr(self, side)
            if kind not in BOUNDARY_KINDS:
                raise ValueError(f"boundary {side}={kind!r}: must be one of {BOUNDARY_KINDS}")
        for a, b in (("x_low", "x_high"), ("y_low", "y_high")):
            if (getattr(self, a) == "periodic") != (getattr(self, b) == "periodic"):
                raise ValueError(f"boundaries {a} and {b}: a direction is periodic on both sides or neither")
        for side in ("x_low", "x_high", "y_low", "y_high"):
            if getattr(self, side) == "thermal":
                T = getattr(self, "T_" + side)
                if not (np.isfinite(T) and T > 0):
                    raise ValueError(f"T_{side}={T}: a thermal wall needs a positive finite temperature")

    @property
    def periodic_x(self):
        return self.x_low == "periodic"

    @property
    def periodic_y(self):
        return self.y_low == "periodic"

    def wall_codes(self):
        code = {"periodic": K.WALL_NONE, "elastic": K.WALL_ELASTIC, "thermal": K.WALL_THERMAL}
        return tuple(code[getattr(self, s)] for s in ("x_low", "x_high", "y_low", "y_high"))

    def wall_temperatures(self):
        return (self.T_x_low, self.T_x_high, self.T_y_low, self.T_y_high)


_KERNEL_CACHE = {}


def kernels_for(boundaries, gravity_on, tc_on):
    """The compiled kernels for these periodic directions, gravity and TC model (the walls' kinds
    and the moments are switches in ``prm``: systems that differ only in those share one copy)."""
    key = (boundaries.periodic_x, boundaries.periodic_y, bool(gravity_on), bool(tc_on))
    if key not in _KERNEL_CACHE:
        _KERNEL_CACHE[key] = K.make_kernels(*key)
    return _KERNEL_CACHE[key]


def shell_factor(gravity_on):
    """k in the list radius 1 + k (s_i + s_j): 1 for the round shells of straight flights, sqrt(2)
    for the square ones of gravity (the circle around their lists)."""
    return float(np.sqrt(2.0)) if gravity_on else 1.0


def list_radius(shell, k=np.sqrt(2.0)):
    """List radius of two shells of half-width ``shell`` (the default k is the square's: an upper bound)."""
    return 1.0 + 2.0 * k * shell


def _check_box(L, periodic, name):
    if periodic and L < 3.0:
        raise ValueError(f"box length {name}={L:.4g}: a periodic direction needs at least 3 diameters")
    if not periodic and L <= 1.0:
        raise ValueError(f"box length {name}={L:.4g}: walls need more than one diameter between them")


def _shell_for_box(shell, Lx, Ly, perx, pery, k):
    """Shrink the shell where a periodic box is too short for 3 cells of list radius."""
    for L, per in ((Lx, perx), (Ly, pery)):
        if per:
            shell = min(shell, 0.999 * (L / 3.0 - 1.0) / (2.0 * k))
    return shell


def _widest_shell(shell, wx, wy, ncx, ncy, b, k):
    """Largest per-particle shell: its list radius fits in two cells (the search reaches two cells
    out), and a periodic direction needs 5 cells so that the search never meets a cell twice."""
    if (b.periodic_x and ncx < 5) or (b.periodic_y and ncy < 5):
        return shell
    return max(shell, 0.999 * (2.0 * min(wx, wy) - 1.0) / (2.0 * k))


def _widest_history_shell(shell, widest, k):
    """Largest shell the rebuild history may give: the one whose list radius is that of a square
    shell of half-width SHELL_HISTORY_MAX (SHELL_HISTORY_MAX itself for square shells, sqrt(2) x
    it for round ones), within the widest shell the grid allows (in a box too small for wider
    shells that is the base shell, and the rule is off)."""
    return max(shell, min(SHELL_HISTORY_MAX * np.sqrt(2.0) / k, widest))


def _cells(L, width, periodic):
    n = max(int(np.floor(L / (width * (1.0 + 1e-9)))), 1)
    return max(n, 3) if periodic else n


@dataclass
class HardDiskSystem:
    """N unit disks (d = m = 1) in the box [0, Lx] x [0, Ly].

    Parameters: positions (N, 2), velocities (N, 2), box lengths, ``Boundaries``,
    gravity g >= 0 (acceleration -g along y), restitution 0 < r <= 1, TC-model
    time tc >= 0 (0 = off), seed for the wall random numbers, ``shell`` the base half-width of
    the neighbour-list shells (shrunk where a periodic box is too short for it). ``moments``:
    accumulate the collisional virial and the energy's Einstein-Helfand moment (``virial``,
    ``helfand_moment``; straight flights only, so not with gravity). ``comoving_shells``: the
    shells move along y with the dense regions (under gravity only; FRAME_EVERY, FRAME_ROWS).

    Shells are round in straight flight (the disk of radius s_i around the list centre) and square
    under gravity (half-width s_i: a parabola leaves a square by quadratic roots); each particle
    chooses its shell at every rebuild from the density of list centres around it and from how
    long its last shell lasted (``kernels.choose_shell``, ``kernels.history_shell``), and the
    particles are renumbered in spatial order every REORDER_EVERY collisions per particle. Shells
    and renumberings decide the order in which events are found, not the dynamics.
    """
    positions: np.ndarray
    velocities: np.ndarray
    Lx: float
    Ly: float
    boundaries: Boundaries = field(default_factory=Boundaries)
    g: float = 0.0
    r: float = 1.0
    tc: float = 0.0
    seed: int = 1
    shell: float = SHELL_HALF_WIDTH
    moments: bool = False
    comoving_shells: bool = False

    # each disk's kinematics share one 64-byte row of ``kin`` (a neighbour read is one cache line)
    x = _column("kin", K.K_X, "x at each disk's own clock")
    y = _column("kin", K.K_Y, "y at each disk's own clock")
    vx = _column("kin", K.K_VX, "x velocity at each disk's own clock")
    vy = _column("kin", K.K_VY, "y velocity at each disk's own clock")
    tl = _column("kin", K.K_TL, "each disk's own clock (local time)")
    cx0 = _column("kin", K.K_CX, "x of each disk's list centre")
    cy0 = _column("kin", K.K_CY, "y of each disk's list centre")
    sh = _column("kin", K.K_SH, "each disk's shell half-width")
    # and its event bookkeeping one 32-byte row of ``evr``
    ev_p = _column("evr", K.R_P, "partner of each disk's predicted event (-1: none)")
    ev_pc = _column("evr", K.R_PC, "the partner's trajectory counter when the event was predicted")
    cnt = _column("evr", K.R_CNT, "trajectory counter (compared for equality only: wrapping is harmless)")
    cnt_rb = _column("evr", K.R_CNT_RB, "trajectory counter at the last list rebuild")
    nl_n = _column("evr", K.R_NL_N, "neighbour-list length")
    ev_kind = _column("evr", K.R_KIND, "kind of each disk's predicted event (kernels.EV_*)")
    ev_dir = _column("evr", K.R_DIR, "shell side or wall of each disk's predicted event")
    _restored: dict = None

    def __post_init__(self):
        #: called with the simulated time between chunks of the event loop (progress while time stalls)
        self.chunk_callback = None
        pos, vel = self._checked_input()
        self.N = pos.shape[0]
        self.gravity_on = self.g > 0.0
        self.tc_on = self.tc > 0.0
        rnl, grid_y0 = self._lay_out_grid()
        if self._restored is None:
            self._check_inside(pos)  # a restored state may sit past a periodic edge until its next rebuild
        b = self.boundaries
        self._init_events, self._run, self._repredict = kernels_for(b, self.gravity_on, self.tc_on)
        self.tree_off, self._tree_size = K.tree_layout(self.N)
        self.P = int(self.tree_off[0])
        # a prediction's pair times and tests, kept until its own event is known (kernels.predict)
        self.pair_scratch = np.zeros((2, K.LIST_CAPACITY))
        self._set_parameters(grid_y0)
        self._frame_collisions = 0  # pair collisions at the last setting of the frame velocity
        restored, self._restored = self._restored, None
        if restored is not None:
            self._restore(restored)
        else:
            self._start(pos, vel)

    def _checked_input(self):
        """Positions and velocities as contiguous float arrays, after every check of the parameters
        that needs no grid; a bad one raises ValueError naming it."""
        pos = np.ascontiguousarray(self.positions, dtype=np.float64)
        vel = np.ascontiguousarray(self.velocities, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 2 or vel.shape != pos.shape:
            raise ValueError("positions and velocities must both have shape (N, 2)")
        if pos.shape[0] < 1:
            raise ValueError("N must be at least 1")
        if not (0.0 < self.r <= 1.0):
            raise ValueError(f"r={self.r}: the restitution coefficient must lie in (0, 1]")
        if not (np.isfinite(self.g) and self.g >= 0.0):
            raise ValueError(f"g={self.g}: gravity must be finite and >= 0 (it points along -y)")
        if not (np.isfinite(self.tc) and self.tc >= 0.0):
            raise ValueError(f"tc={self.tc}: the TC-model time must be >= 0")
        b = self.boundaries
        if self.moments and self.g > 0:
            raise ValueError("moments=True needs g = 0 (the Helfand moment assumes straight flights)")
        if self.g > 0 and b.periodic_y:
            raise ValueError("g > 0 needs walls in y (gravity along a periodic direction has no steady state)")
        if self.comoving_shells and not self.g > 0:
            raise ValueError("comoving_shells=True needs g > 0 (the shells that move along y are the square ones of gravity)")
        if not np.all(np.isfinite(pos)) or not np.all(np.isfinite(vel)):
            raise ValueError("positions and velocities must be finite")
        _check_box(self.Lx, b.periodic_x, "Lx")
        _check_box(self.Ly, b.periodic_y, "Ly")
        return pos, vel

    def _lay_out_grid(self):
        """The shell (shrunk for a short periodic box) and the grid of cells over the list centres,
        with spare rows beyond the walls for a moving shell frame. Returns the base list radius and
        the y of the grid's lower edge."""
        b = self.boundaries
        self.shell_k = shell_factor(self.gravity_on)
        self.shell = _shell_for_box(float(self.shell), self.Lx, self.Ly, b.periodic_x, b.periodic_y, self.shell_k)
        if not self.shell > 0:
            raise ValueError(f"shell={self.shell}: the neighbour-list shell must be positive")
        rnl = list_radius(self.shell, self.shell_k)
        self.ncx = _cells(self.Lx, rnl, b.periodic_x)
        self.ncy = _cells(self.Ly, rnl, b.periodic_y)
        self.wx = self.Lx / self.ncx
        self.wy = self.Ly / self.ncy
        # a moving shell frame keeps list centres that may lie beyond the walls: rows of cells there
        frame_rows = FRAME_ROWS if self.comoving_shells else 0
        self.ncy += 2 * frame_rows
        return rnl, -frame_rows * self.wy

    def _set_parameters(self, grid_y0):
        """The kernels' parameter array ``prm`` (kernels.P_*): box, cells, collision rules, walls, shells."""
        b = self.boundaries
        self.prm = np.zeros(K.N_PRM)
        self.prm[K.P_LX], self.prm[K.P_LY] = self.Lx, self.Ly
        self.prm[K.P_WX], self.prm[K.P_WY] = self.wx, self.wy
        self.prm[K.P_G], self.prm[K.P_R], self.prm[K.P_TC] = self.g, self.r, self.tc
        self.prm[K.P_TW:K.P_TW + 4] = b.wall_temperatures()
        self.prm[K.P_WALL_KIND:K.P_WALL_KIND + 4] = b.wall_codes()
        self.prm[K.P_RESAMPLE] = float(b.resample_tangential)  # read only at a thermal wall
        self.prm[K.P_MOMENTS] = float(self.moments)
        self.prm[K.P_SHELL] = self.shell
        self.prm[K.P_SHELL_K] = self.shell_k
        self.prm[K.P_GRID_Y0] = grid_y0
        self.prm[K.P_SHELL_MAX] = _widest_shell(self.shell, self.wx, self.wy, self.ncx, self.ncy, b, self.shell_k)
        self.prm[K.P_LIST_TARGET] = SHELL_LIST_TARGET
        self.prm[K.P_HIST_SHELL_MAX] = _widest_history_shell(self.shell, self.prm[K.P_SHELL_MAX], self.shell_k)
        self.prm[K.P_HIST_FEW], self.prm[K.P_HIST_MANY] = SHELL_HISTORY_FEW, SHELL_HISTORY_MANY

    def _array_lengths(self):
        """Entries of each length kind of ``kernels.STATE_ARRAYS`` in this system."""
        return dict(disk=self.N, cell=self.ncx * self.ncy, tc=self.N if self.tc_on else 1,
                    moments=self.N if self.moments else 1)

    def _start(self, pos, vel):
        """A fresh state: the disks in spatial order at local time 0, every list and event built;
        overlapping disks raise ValueError."""
        lengths = self._array_lengths()
        # clocks, list centres, counters and list lengths start at 0 (the lists are built below)
        for name, length, entry, dtype in K.STATE_ARRAYS:
            setattr(self, name, aligned_full((lengths.get(length, length),) + entry, 0, dtype=dtype))
        order = spatial_order(pos[:, 0], pos[:, 1], self.Lx, self.Ly)
        self.x = pos[order, 0].copy()
        self.y = pos[order, 1].copy()
        self.vx = vel[order, 0].copy()
        self.vy = vel[order, 1].copy()
        self.tlast[:] = -1e300  # no collision yet (the TC model's last-collision times)
        self.sh = self.shell
        self.ev_p = -1
        self.rng[:] = seed_state(self.seed)
        self.tree_t = aligned_full(self._tree_size, np.inf)
        self.time_offset = 0.0
        dmin = min_pair_distance(self)
        if dmin < 1.0 - 1e-9:
            raise ValueError(f"initial positions overlap: closest pair at distance {dmin:.6g} < 1")
        self._pack()
        if self._init_all_events() != 0:
            raise ValueError("initial positions are too crowded for the neighbour lists (overlapping disks?)")

    def _restore(self, d):
        """The state of a checkpoint (``state_dict``, checked by ``check_state_dict``); an array of
        another shape or dtype than this system's raises ValueError naming it."""
        lengths = self._array_lengths()
        for name, length, entry, dtype in K.STATE_ARRAYS:
            a = np.asarray(d[name])
            shape = (lengths.get(length, length),) + entry
            if a.shape != shape or a.dtype != dtype:
                raise ValueError(f"checkpoint array {name}: {a.dtype}{list(a.shape)}, this system needs "
                                 f"{np.dtype(dtype)}{list(shape)}")
            setattr(self, name, aligned_full(shape, a, dtype=dtype))
        leaves = np.asarray(d["ev_time"], dtype=np.float64)
        if leaves.shape != (self.N,):
            raise ValueError(f"checkpoint array ev_time: {list(leaves.shape)} entries, this system needs [{self.N}]")
        self.tree_t = aligned_full(self._tree_size, np.inf)
        self.tree_t[self.P:self.P + self.N] = leaves
        K.tree_fill(self.tree_t, self.tree_off, self.N)
        self.time_offset = float(d["time_offset"])
        self.prm[K.P_FRAME_D] = float(d["frame_d"])
        self.prm[K.P_FRAME_W] = float(d["frame_w"])
        self._frame_collisions = int(d["frame_collisions"])
        self._pack()
        self.prm[K.P_SHELL_INUSE] = max(self.shell, float(np.max(self.sh)), float(np.max(self.cell_smax)))

    def _check_inside(self, pos):
        b = self.boundaries
        for axis, L, periodic in ((0, self.Lx, b.periodic_x), (1, self.Ly, b.periodic_y)):
            c = pos[:, axis]
            lo, hi = (0.0, L) if periodic else (0.5 - 1e-9, L - 0.5 + 1e-9)
            if c.min() < lo or c.max() > hi:
                name = "xy"[axis]
                raise ValueError(f"initial {name} positions outside [{lo:g}, {hi:g}] (disk centres must be inside the box)")

    def _pack(self):
        """The kernels' arrays into one huge-page block (``pack_state_arrays``); the old block is freed
        once no array refers to it."""
        self._arena = pack_state_arrays(self, self._kernel_arrays())
        limit = (last_level_cache_bytes() * LOOKAHEAD_CACHE_FRACTION if LOOKAHEAD_MIN_BYTES is None
                 else LOOKAHEAD_MIN_BYTES)
        self.prm[K.P_LOOKAHEAD] = 1.0 if self.nbytes() > limit else 0.0

    def _kernel_arrays(self):
        """Names of the arrays the kernels read (the ``State`` fields that are arrays)."""
        return [f for f in K.State._fields if isinstance(getattr(self, f), np.ndarray)]

    def set_restitution(self, r):
        """Change the restitution coefficient (e.g. elastic equilibration, then the run's r)."""
        if not (0.0 < r <= 1.0):
            raise ValueError(f"r={r}: the restitution coefficient must lie in (0, 1]")
        self.r = float(r)
        self.prm[K.P_R] = self.r

    def set_wall_temperature(self, side, T):
        """Change a thermal wall's temperature between runs of the event loop (e.g. a feedback on
        the gas temperature next to it). ``side``: 'x_low', 'x_high', 'y_low' or 'y_high'.

        Only the emission law of later wall collisions changes, so no event is invalidated;
        the ``boundaries`` record is replaced too, so a checkpoint's rebuild sees the new value.
        """
        sides = ("x_low", "x_high", "y_low", "y_high")
        if side not in sides:
            raise ValueError(f"side={side!r}: must be one of {sides}")
        if getattr(self.boundaries, side) != "thermal":
            raise ValueError(f"side={side!r} is not a thermal wall")
        T = float(T)
        if not (np.isfinite(T) and T > 0):
            raise ValueError(f"T={T}: a thermal wall needs a positive finite temperature")
        self.prm[K.P_TW + sides.index(side)] = T
        self.boundaries = replace(self.boundaries, **{"T_" + side: T})

    # -- running -------------------------------------------------------------
    def state(self):
        """The arrays the kernels work on, packed as one ``kernels.State`` (built afresh at each
        call: renumbering and checkpoint loading replace arrays)."""
        return K.State(*(getattr(self, f) for f in K.State._fields))

    def _call_run(self, t_stop, max_pair):
        status = self._run(t_stop, max_pair, self.state())
        if status < 0:
            what = {K.ERR_NAN: "a NaN event time", K.ERR_BACKWARDS: "an event earlier than the previous one",
                    K.ERR_CELL_FULL: "an overfull cell (overlapping disks)",
                    K.ERR_LIST_FULL: "an overfull neighbour list (overlapping disks)"}[status]
            raise SimulationError(f"event loop stopped on {what} at t={self.time:.6g}")
        return status

    def _init_all_events(self):
        """Neighbour lists and events from scratch; every particle must be at local time 0."""
        return self._init_events(0.0, self.state())

    def _settle(self, t_local):
        """Bring every particle to local time t_local and move the time origin there."""
        st = self.state()
        K.sync_all(t_local, st, self.gravity_on)
        K.rebase(t_local, st)
        self.time_offset += t_local
        if self.ctr[K.C_PAIR] - self.ctr[K.C_LAST_REORDER] >= REORDER_EVERY * self.N:
            self._reorder()

    def _reorder(self):
        """Renumber the particles in spatial order and rebuild lists and events (all at local time 0).

        In a fluid the particles drift away from their memory neighbours; the event
        loop then misses the cache on most neighbour reads. Trajectories are unchanged.
        """
        order = spatial_order(self.x, self.y, self.Lx, self.Ly)
        for name in ("x", "y", "vx", "vy", "tl", "cnt", "sh", "cnt_rb"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))
        if self.tc_on:
            self.tlast = np.ascontiguousarray(self.tlast[order])
        if self.moments:
            self.tv = np.ascontiguousarray(self.tv[order])
        self.ctr[K.C_LAST_REORDER] = self.ctr[K.C_PAIR]
        self._pack()
        self.prm[K.P_FRAME_D] = 0.0  # every list is rebuilt: the shell frame back at the box
        if self._init_all_events() != 0:
            raise SimulationError("neighbour lists overflowed while renumbering (overlapping disks?)")

    def advance_by(self, duration):
        """Run the dynamics for a span of simulated time."""
        if duration < 0:
            raise ValueError("duration must be >= 0")
        origin = self.time_offset
        self._run_chunked(float(duration), np.iinfo(np.int64).max)
        # a new frame velocity on the way settles the particles and moves the time origin
        self._settle(float(duration) - (self.time_offset - origin))

    def advance_collisions(self, n_pair):
        """Run until n_pair more pair collisions have happened (stops at an event time)."""
        target = int(self.ctr[K.C_PAIR] + n_pair)
        status = self._run_chunked(np.inf, target)
        t_local = float(K.latest_clock(self.tl)) if status == K.ST_COLLISIONS else 0.0
        self._settle(t_local)

    def _run_chunked(self, t_stop, target):
        """The event loop up to local time t_stop or ``target`` pair collisions, in chunks
        (``CHUNK_PER_PARTICLE``); raises InelasticCollapseError when simulated time stalls.
        With comoving shells the frame gets a new velocity between chunks every FRAME_EVERY
        collisions per particle (which settles the particles and moves the time origin)."""
        chunk = max(int(CHUNK_PER_PARTICLE * self.N), CHUNK_MIN)
        t_prev = t_now = 0.0  # local time: every particle was settled at 0
        while True:
            if self.comoving_shells and self._frame_due(t_now):
                self._move_frame(t_now)
                t_stop -= t_now
                t_prev = t_now = 0.0
            c0 = int(self.ctr[K.C_PAIR])
            status = self._call_run(t_stop, min(target, c0 + chunk))
            if status != K.ST_COLLISIONS or self.ctr[K.C_PAIR] >= target:
                return status
            t_now = float(K.latest_clock(self.tl))
            self._check_collapse(int(self.ctr[K.C_PAIR]) - c0, c0, t_prev, t_now)
            t_prev = t_now
            if self.chunk_callback is not None:
                self.chunk_callback(self.time_offset + t_now)

    def _frame_due(self, t_local):
        """A new frame velocity every FRAME_EVERY collisions per particle, and sooner once the frame has
        moved by half its spare rows (then it is brought back: list centres must stay on the grid)."""
        if self.ctr[K.C_PAIR] - self._frame_collisions >= FRAME_EVERY * self.N:
            return True
        offset = self.prm[K.P_FRAME_D] + self.prm[K.P_FRAME_W] * t_local
        return abs(offset) > self._frame_reach()

    def _frame_reach(self):
        """How far the shell frame may move before it is brought back: half its spare rows."""
        return 0.5 * FRAME_ROWS * self.wy

    def _move_frame(self, t_local):
        """Settle every particle at local time t_local and give the shell frame the mean vertical
        velocity of the particles in dense regions (those whose shells kept the widths of a dense
        fluid), where the collective motion of a cluster is what moves particles out of their
        shells; every event is predicted anew (the lists stay valid: the frame's offset is
        continuous). When the frame has moved by half its rows of spare cells, it is brought
        back (offset 0) and every list rebuilt."""
        self._settle(t_local)
        dense = self.sh <= self.prm[K.P_HIST_SHELL_MAX] * (1.0 + 1e-12)
        self.prm[K.P_FRAME_W] = float(np.mean(self.vy[dense])) if np.any(dense) else 0.0
        self._frame_collisions = int(self.ctr[K.C_PAIR])
        if abs(self.prm[K.P_FRAME_D]) > self._frame_reach():
            self.prm[K.P_FRAME_D] = 0.0
            if self._init_all_events() != 0:
                raise SimulationError("neighbour lists overflowed while the shell frame was reset (overlapping disks?)")
        else:
            self._repredict(self.state())

    def _check_collapse(self, n_chunk, c_before, t_prev, t_now):
        elapsed = self.time_offset + t_prev
        if c_before < CHUNK_MIN or elapsed <= 0.0:
            return  # no mean rate to compare with yet
        mean_rate = c_before / elapsed
        dt = t_now - t_prev
        if dt > n_chunk / (COLLAPSE_RATE_FACTOR * mean_rate):
            return
        model = f"t_c = {self.tc:g}" if self.tc_on else "no TC model"
        cure = "a larger t_c (simulate.py --tc)" if self.tc_on else "the TC model (simulate.py --tc, e.g. --tc 1e-3)"
        raise InelasticCollapseError(
            f"inelastic collapse at t = {self.time_offset + t_now:.6g} (r = {self.r:g}, {model}): {n_chunk} pair "
            f"collisions in a time of {dt:.3g}, over {COLLAPSE_RATE_FACTOR:.0e} times the run's mean rate; use "
            f"{cure} or a larger r (where collapse sets in: docs/run-outputs.md)")

    # -- observables -----------------------------------------------------------
    @property
    def ev_t(self):
        """Each particle's predicted event time (a view of the tree's leaves)."""
        return self.tree_t[self.P:self.P + self.N]

    @property
    def time(self):
        return self.time_offset

    @property
    def pair_collisions(self):
        return int(self.ctr[K.C_PAIR])

    @property
    def events(self):
        return int(self.ctr[K.C_EVENTS])

    @property
    def positions_now(self):
        return np.column_stack((self.x, self.y))

    @property
    def velocities_now(self):
        return np.column_stack((self.vx, self.vy))

    def kinetic_energy(self):
        return 0.5 * float(np.dot(self.vx, self.vx) + np.dot(self.vy, self.vy))

    def temperature(self):
        """Granular temperature in 2D: kinetic energy per particle in the centre-of-mass frame."""
        ux, uy = self.vx.mean(), self.vy.mean()
        return 0.5 * float(np.mean((self.vx - ux) ** 2 + (self.vy - uy) ** 2))

    @property
    def dissipated_energy(self):
        return float(self.acc[K.A_DISSIPATED])

    def wall_impulse(self, wall):
        return float(self.acc[K.A_IMPULSE + wall])

    def wall_energy(self, wall):
        return float(self.acc[K.A_WALL_ENERGY + wall])

    def virial(self):
        """Collisional virial per axis, (sum (x_i - x_j) dp_x,i, sum (y_i - y_j) dp_y,i) over all pair collisions.

        In a periodic box P_aa = (N T_aa + W_aa / t) / A over a span t; the scalar
        pressure is the mean of the two axes.
        """
        self._need_moments()
        return float(self.acc[K.A_VIRIAL_XX]), float(self.acc[K.A_VIRIAL_YY])

    def helfand_moment(self):
        """The energy's Einstein-Helfand moment G = (G_x, G_y) accumulated since the start, now.

        G_a(t) - G_a(0) is the time integral of the energy current: the kinetic part
        sum_k v_k,a e_k dt (flights finished in the kernel, plus the flights under way
        up to now) and the collisional transfer sum (r_i - r_j)_a de_i. Valid at the
        system's common time (after ``advance_by`` / ``advance_collisions``).
        """
        self._need_moments()
        e = 0.5 * (self.vx * self.vx + self.vy * self.vy)
        dt = self.tl - self.tv  # flights under way, up to each particle's clock (all equal after a settle)
        gx = self.acc[K.A_HELFAND_KIN_X] + self.acc[K.A_HELFAND_COL_X] + float(np.dot(e * self.vx, dt))
        gy = self.acc[K.A_HELFAND_KIN_Y] + self.acc[K.A_HELFAND_COL_Y] + float(np.dot(e * self.vy, dt))
        return float(gx), float(gy)

    def helfand_parts(self):
        """(kinetic_x, kinetic_y, collisional_x, collisional_y) parts of ``helfand_moment``."""
        self._need_moments()
        e = 0.5 * (self.vx * self.vx + self.vy * self.vy)
        dt = self.tl - self.tv
        return (float(self.acc[K.A_HELFAND_KIN_X] + np.dot(e * self.vx, dt)),
                float(self.acc[K.A_HELFAND_KIN_Y] + np.dot(e * self.vy, dt)),
                float(self.acc[K.A_HELFAND_COL_X]), float(self.acc[K.A_HELFAND_COL_Y]))

    def shear_parts(self):
        """(kinetic_xy, kinetic_d, collisional_xy, collisional_d): the Einstein-Helfand moments of the two
        independent traceless components of the momentum flux, now.

        xy: sum_k x_k p_y,k, whose time derivative is sum v_x v_y plus the jumps (x_i - x_j) dp_y,i at
        the collisions (minimum-image separations); d: sum_k (x_k p_x,k - y_k p_y,k) / 2, derivative
        sum (v_x^2 - v_y^2) / 2 plus half the difference of the diagonal virials. Each grows with a
        mean-squared increment 2 A T eta tau in equilibrium (eta the shear viscosity). Valid at the
        system's common time, like ``helfand_moment``.
        """
        self._need_moments()
        dt = self.tl - self.tv
        a = self.acc
        return (float(a[K.A_SHEAR_KIN_XY] + np.dot(self.vx * self.vy, dt)),
                float(a[K.A_SHEAR_KIN_D] + np.dot(0.5 * (self.vx * self.vx - self.vy * self.vy), dt)),
                float(a[K.A_VIRIAL_XY]), float(0.5 * (a[K.A_VIRIAL_XX] - a[K.A_VIRIAL_YY])))

    def _need_moments(self):
        if not self.moments:
            raise RuntimeError("this system was built without moments=True")

    def counters(self):
        c = self.ctr
        return dict(pair_collisions=int(c[K.C_PAIR]), events=int(c[K.C_EVENTS]), stale_events=int(c[K.C_STALE]),
                    list_rebuilds=int(c[K.C_REBUILD]), wall_events=int(c[K.C_WALL]),
                    tc_elastic_collisions=int(c[K.C_TC_ELASTIC]))

    def nbytes(self):
        """Bytes of the arrays the kernels read (the working set the look-ahead's threshold,
        ``LOOKAHEAD_MIN_BYTES``, is measured against)."""
        return sum(getattr(self, f).nbytes for f in self._kernel_arrays())

    # -- checkpoints -----------------------------------------------------------
    def state_dict(self):
        """A checkpoint: the state's arrays (``kernels.STATE_ARRAYS``) and what else a resumed run
        needs to go on bit for bit (``CHECKPOINT_KEYS``); the event tree is kept as its leaves."""
        d = {name: getattr(self, name).copy() for name, *_ in K.STATE_ARRAYS}
        d["ev_time"] = self.ev_t.copy()
        d["time_offset"] = np.array(self.time_offset)
        d["shell"] = np.array(self.shell)
        d["comoving_shells"] = np.array(bool(self.comoving_shells))  # it decides the grid and the event order
        d["frame_d"] = np.array(float(self.prm[K.P_FRAME_D]))
        d["frame_w"] = np.array(float(self.prm[K.P_FRAME_W]))
        d["frame_collisions"] = np.array(int(self._frame_collisions))
        return d

    @classmethod
    def from_state_dict(cls, d, Lx, Ly, boundaries, g, r, tc, seed, moments=False):
        """The system a ``state_dict`` was taken from (its base shell and comoving shells come from
        the dict). A dict of another layout, or whose arrays do not fit the box and parameters given,
        raises ValueError."""
        check_state_dict(d)
        kin = np.asarray(d["kin"])
        if kin.ndim != 2 or kin.shape[1] != K.N_KIN:
            raise ValueError(f"checkpoint array kin: shape {list(kin.shape)}, not (N, {K.N_KIN})")
        pos = kin[:, [K.K_X, K.K_Y]]
        vel = kin[:, [K.K_VX, K.K_VY]]
        return cls(pos, vel, Lx, Ly, boundaries, g, r, tc, seed, float(d["shell"]), moments,
                   comoving_shells=bool(d["comoving_shells"]), _restored=d)


#: what a checkpoint (``HardDiskSystem.state_dict``) holds: the state's arrays, the event times
#: (the tree's leaves), the time origin, the base shell and the shell frame
CHECKPOINT_KEYS = tuple(name for name, *_ in K.STATE_ARRAYS) + (
    "ev_time", "time_offset", "shell", "comoving_shells", "frame_d", "frame_w", "frame_collisions")


def check_state_dict(d):
    """Raise ValueError unless ``d`` has exactly the keys of this engine's checkpoints
    (``CHECKPOINT_KEYS``): one of another layout cannot resume bit for bit, and is refused whole."""
    missing = [k for k in CHECKPOINT_KEYS if k not in d]
    unknown = sorted(k for k in d if k not in CHECKPOINT_KEYS)
    if missing or unknown:
        parts = [f"{what} {', '.join(keys)}" for what, keys in (("no", missing), ("unknown", unknown)) if keys]
        raise ValueError(f"not a checkpoint of this engine's layout ({'; '.join(parts)})")


def spatial_order(x, y, Lx, Ly):
    """Permutation sorting points along a Morton (Z-order) curve of unit cells."""
    kx = np.clip(np.floor(np.mod(x, Lx)), 0, 65535).astype(np.uint64)
    ky = np.clip(np.floor(np.mod(y, Ly)), 0, 65535).astype(np.uint64)
    return np.argsort(_spread_bits(kx) | (_spread_bits(ky) << np.uint64(1)), kind="stable")


def _spread_bits(v):
    v = v & np.uint64(0xFFFF)
    v = (v | (v << np.uint64(8))) & np.uint64(0x00FF00FF)
    v = (v | (v << np.uint64(4))) & np.uint64(0x0F0F0F0F)
    v = (v | (v << np.uint64(2))) & np.uint64(0x33333333)
    v = (v | (v << np.uint64(1))) & np.uint64(0x55555555)
    return v


def min_pair_distance(system):
    """Smallest centre distance over all pairs at the system's common time, from a fresh grid
    (independent of the neighbour lists, so it also checks them)."""
    b = system.boundaries
    return K.min_distance_bruteforce_cells(system.x, system.y, system.Lx, system.Ly, b.periodic_x, b.periodic_y)
