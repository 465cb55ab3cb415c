"""Event-driven dynamics of hard disks (d = m = 1) in numba.

Algorithm (one event per particle, a tournament tree over particles, lazy
invalidation by trajectory counters):

* every particle keeps its own clock ``tl`` and its state (x, y, vx, vy) at that
  clock; it is advanced only when it takes part in an event;
* every particle holds one predicted event (pair collision, shell exit or
  wall) and the trajectory counter of its partner at prediction time; an event
  whose partner's counter has moved on is stale and the particle is simply
  re-predicted when it pops (Lubachevsky's scheme);
* when a particle is re-predicted, each neighbour whose own event is later than
  the new pair time takes that pair event too, which keeps the invariant that a
  particle's stored time never exceeds its true next event or the stored time of a
  partner that will offer it anew. Each of the two is kept only where it can happen: a
  particle keeps a pair for itself only if it is no later than the neighbour's own event,
  and offers it only if it is no later than its own new event; whichever disk pops first
  predicts again and offers the pair anew if it still stands, so a pair later than either
  disk's event could only go stale (the two rules halved the stale events per collision
  twice: 0.47-0.60 to 0.15-0.20 in periodic disks);
* the minimum over particles is kept in an 8-ary tree of times (``tree_t``): leaf
  P + i holds particle i's event time, every other node the earliest time of its 8
  children, which lie side by side in one 64-byte cache line. A change climbs one
  line per level (6 levels at N = 1.6e5, where a binary tree climbs 18), an earlier
  time only as far as it lowers a minimum; the next event is found by descending
  from the root to the first child holding the root's time, so among equal times
  the lowest particle index goes first, as in a binary tournament tree;
* candidates come from neighbour lists: particle i keeps a list centre c_i (its
  position when the list was built) and may move within its shell around it before a
  shell-exit event rebuilds its list; the lists hold exactly the pairs that can touch
  before one of them leaves its shell (kept symmetric). A grid of cells over the list
  centres finds them. In straight flight the shell is the disk |r_i - c_i| < s_i
  (``round_exit``), and two disks can touch only if |c_i - c_j| < 1 + s_i + s_j. Under
  gravity it is the square |x_i - cx_i|, |y_i - cy_i| < s_i, whose parabolic exits are
  quadratic roots (a disk would need a quartic); two disks can touch only if c_j - c_i lies
  within one diameter of the square of half-width s_i + s_j (a rounded square). For the same
  list radius the disk has pi/2 times the square's area: fewer rebuilds, or shorter lists.
* the shell half-width s_i is chosen at every rebuild from the density of list
  centres around c_i (``choose_shell``), sized for a fixed number of list
  neighbours: a little wider than the base width in a crystal, whose lists still
  hold just the six nearest neighbours, wider in a fluid, and widest in a dilute
  gas, whose particles would otherwise rebuild their lists many times per free
  path. The cells are as wide as the base list radius; a wider shell makes the
  search reach two cells out, and each cell carries an upper bound of its members'
  shells (``cell_smax``) so that far cells that cannot hold a partner are skipped.
* wall roots are computed only for particles whose shell box reaches a wall.
* when an event pops, the loop prefetches (``prefetch``) the rows its predictions will read:
  the disk's list and, for a collision, its partner's list and both disks' neighbours' rows
  and tree leaves. In a system larger than the cache these reads miss; issued together at the
  start they overlap with one another and with the collision's arithmetic. In a system larger than
  the cache (``P_LOOKAHEAD``) a colliding pair leaves the tree when it pops (``tree_remove_pair``), so
  the root holds the next event, whose rows load during this one (its disk's while the collision is
  computed, its neighbours' and partner's between the two predictions); the predictions read the
  partner's old time (``predict``'s ``hidden``), so the trajectories do not change. When the
  guess stands the next pop skips the descent: the predictions only lower leaves, so if every time
  they wrote is later than the guessed one, the guessed disk is still the lowest index holding the
  root's time.

Stability follows Bannerman, Strobl, Formella and Poeschel (2014): a pair that
overlaps by round-off and approaches collides now, a pair that overlaps and
recedes is left alone; the collision normal is normalised by the actual
distance, so round-off cannot let disks pass through each other or a wall.

Which directions are periodic, whether there is gravity and whether the TC model
is on are compile-time constants of ``make_kernels`` (LLVM removes the dead
branches), and the numba cache keeps one compiled copy per combination. Each
wall's kind, the tangential resampling and the transport moments are switches
in ``prm``: systems that differ only in those share one copy (read at run time
they cost nothing measurable; the TC model's branch cost about 15 % of a periodic
collision, ``studies/engine_compiled_variants.md``).

Transport moments (``P_MOMENTS``): every pair collision adds (r_i - r_j) . dp_i
per axis (and (x_i - x_j) dp_y,i off the diagonal) to the collisional virial, and
(r_i - r_j) de_i to the collisional part of the energy's Einstein-Helfand moment; each
particle k carries the time ``tv[k]`` since which its velocity is constant, so the kinetic
parts (the integrals of v_k e_k dt, of v_x v_y dt and of (v_x^2 - v_y^2)/2 dt) are added
flight by flight when the velocity changes. Both need only what the collision
already computes.

Walls: index 0 = x low, 1 = x high, 2 = y low, 3 = y high. A disk touches the
wall at x = 0 when its centre is at x = 1/2. Gravity, when on, is -g along y.
"""
from collections import namedtuple

import numba as nb
import numpy as np

from .prefetch import prefetch
from .rng import normal, uniform_open0

INF = np.inf

# event kinds
EV_PAIR = 0
EV_SHELL = 1
EV_WALL = 2

#: columns of the kinematics array ``kin`` (N x 8 float64, one 64-byte cache line per disk):
#: position and velocity at the disk's own clock, the clock, list centre and shell half-width
K_X, K_Y, K_VX, K_VY, K_TL, K_CX, K_CY, K_SH = 0, 1, 2, 3, 4, 5, 6, 7
N_KIN = 8
#: columns of the event record ``evr`` (N x 8 int32, 32 bytes per disk): predicted partner and its
#: trajectory counter at prediction, the disk's trajectory counter and its value at the last list
#: rebuild, list length, event kind and direction (shell side or wall); the last column is padding
R_P, R_PC, R_CNT, R_CNT_RB, R_NL_N, R_KIND, R_DIR = 0, 1, 2, 3, 4, 5, 6
N_EVR = 8

# indices into the float parameter array ``prm``
P_LX, P_LY, P_WX, P_WY, P_G, P_R, P_TC = 0, 1, 2, 3, 4, 5, 6
P_TW = 7  # wall temperatures at 7..10
P_SHELL = 11  # base shell half-width s
P_SHELL_MAX = 12  # largest per-particle shell half-width (= P_SHELL: every shell is the base one)
P_LIST_TARGET = 13  # neighbours a dilute particle's shell is sized for (see ``choose_shell``)
P_HIST_SHELL_MAX = 14  # widest shell the rebuild history may give (= P_SHELL: the box has no room for wider ones)
P_HIST_FEW, P_HIST_MANY = 15, 16  # trajectory changes per rebuild below which a shell widens, above which it narrows
P_SHELL_INUSE = 17  # an upper bound of every shell in use (it sets how far a list search looks)
# k in the list radius 1 + k (s_i + s_j): 1 for round shells (straight flights), sqrt(2) for square ones,
# whose rounded-square lists lie within that circle; it sizes the cells and the density rule's shells
P_SHELL_K = 18
P_FRAME_D, P_FRAME_W = 19, 20  # shell frame: vertical offset D at local time 0 and velocity W (D(t) = D + W t)
P_GRID_Y0 = 21  # y of the cell grid's lower edge (below 0 when the grid has rows beyond the box for a moving frame)
P_LOOKAHEAD = 22  # > 0: while a collision is computed, find the next event and prefetch its rows (``run``)
# switches read at run time (> 0: on), not compiled in (see the module docstring)
P_MOMENTS = 23  # the transport moments (``pair_event``, ``wall_event``)
P_RESAMPLE = 24  # a thermal wall redraws the tangential velocity too
P_WALL_KIND = 25  # 25..28: each wall's kind (WALL_*: x low, x high, y low, y high)
N_PRM = 29

#: a wall is looked at only when it lies within this distance of the shell box (round-off margin)
WALL_MARGIN = 1e-6

# indices into the accumulator array ``acc``
A_DISSIPATED = 0  # energy lost in pair collisions
A_IMPULSE = 1  # 1..4 momentum given to each wall (magnitude)
A_WALL_ENERGY = 5  # 5..8 energy given to the gas by each wall
# transport moments, accumulated only when a scene asks for them (``P_MOMENTS``):
A_VIRIAL_XX, A_VIRIAL_YY = 9, 10  # sum over pair collisions of (r_i - r_j)_a (dp_i)_a
A_HELFAND_COL_X, A_HELFAND_COL_Y = 11, 12  # collisional transfer of the energy moment: (x_i - x_j) de_i
A_HELFAND_KIN_X, A_HELFAND_KIN_Y = 13, 14  # integral of sum_k v_k e_k dt over finished flights
# the momentum flux's moments (shear viscosity): the off-diagonal virial sum (x_i - x_j) (dp_y)_i, equal to
# sum (y_i - y_j) (dp_x)_i for disks, and the kinetic integrals of sum_k v_x v_y dt and sum_k (v_x^2 - v_y^2)/2 dt
A_VIRIAL_XY = 15
A_SHEAR_KIN_XY, A_SHEAR_KIN_D = 16, 17
N_ACC = 18

# indices into the counter array ``ctr``
C_PAIR, C_EVENTS, C_STALE, C_REBUILD, C_WALL, C_TC_ELASTIC, C_ERROR, C_LAST_REORDER = 0, 1, 2, 3, 4, 5, 6, 7
N_CTR = 8

# status codes of ``run``
ST_TIME, ST_COLLISIONS = 0, 1
ERR_NAN, ERR_BACKWARDS, ERR_CELL_FULL, ERR_LIST_FULL = -1, -2, -3, -4

WALL_ELASTIC, WALL_THERMAL, WALL_NONE = 0, 1, 2


@nb.njit(cache=True, inline="always", error_model="numpy")
def pair_time_flat(dx, dy, dvx, dvy):
    """Time to contact of two unit disks at offset (dx, dy) with relative velocity (dvx, dvy), and m:
    they touch if and only if m > 0 (they approach, d . dv < 0, and their paths come within one
    diameter, discriminant > 0). The time is the smaller root of |d + dv t| = 1 in the stable form
    arg / (sqrt(disc) - b), 0 for a pair overlapping by round-off; where m <= 0 it means nothing.

    Which pairs approach, and which of those meet, cannot be predicted from one neighbour to the
    next: a mispredicted branch per neighbour cost more than the arithmetic it skips. So every
    quantity is computed and the caller folds m into its own tests as one minimum (two tests
    joined by ``and``, or even ``&``, compile to two branches).
    """
    b = dx * dvx + dy * dvy
    arg = dx * dx + dy * dy - 1.0
    v2 = dvx * dvx + dvy * dvy
    disc = b * b - v2 * arg
    # an overlap by round-off (arg <= 0) gives a time <= 0: the pair touches now
    dt = max(arg / (np.sqrt(max(disc, 0.0)) - b), 0.0)
    return dt, min(-b, disc)


@nb.njit(cache=True, inline="always", error_model="numpy")
def linear_exit(pos, vel, lo, hi):
    """Time and side (0 low, 1 high) at which linear motion leaves [lo, hi]."""
    if vel > 0.0:
        return max((hi - pos) / vel, 0.0), 1
    if vel < 0.0:
        return max((lo - pos) / vel, 0.0), 0
    return INF, -1


@nb.njit(cache=True, inline="always", error_model="numpy")
def round_exit(px, py, vx, vy, s):
    """Time at which straight motion from offset (px, py) leaves the circle of radius s around
    the origin; 0 if it is not inside (round-off at the rim)."""
    arg = s * s - (px * px + py * py)
    if arg <= 0.0:
        return 0.0
    v2 = vx * vx + vy * vy
    if v2 <= 0.0:
        return INF
    b = px * vx + py * vy
    root = np.sqrt(b * b + v2 * arg)
    if b > 0.0:
        return arg / (b + root)
    return (root - b) / v2


@nb.njit(cache=True, inline="always", error_model="numpy")
def fall_time(h, vy, g):
    """Time until y - g t^2/2 + vy t drops by h (h >= 0) under gravity g > 0."""
    if h <= 0.0 and vy <= 0.0:
        return 0.0
    disc = vy * vy + 2.0 * g * h
    if disc < 0.0:
        disc = 0.0
    if vy >= 0.0:
        return (vy + np.sqrt(disc)) / g
    return max(2.0 * h / (-vy + np.sqrt(disc)), 0.0)


@nb.njit(cache=True, inline="always", error_model="numpy")
def rise_time(h, vy, g):
    """Time until the height rises by h (h >= 0) under gravity g > 0; inf if never."""
    if vy <= 0.0:
        return INF
    if h <= 0.0:
        return 0.0
    disc = vy * vy - 2.0 * g * h
    if disc < 0.0:
        return INF
    return 2.0 * h / (vy + np.sqrt(disc))


#: room in each neighbour list and in each cell of list centres; an overflow stops the run
LIST_CAPACITY = 24
CELL_CAPACITY = 16

#: The arrays that carry a run, one row each: name, length, the shape of one entry, dtype. Length
#: "disk" is one entry per disk, "cell" one per cell of the grid of list centres, "tc" and "moments"
#: one per disk with the TC model or the transport moments (else a single unused entry), a number a
#: fixed length. ``HardDiskSystem`` allocates them from this table and a checkpoint holds them
#: (``HardDiskSystem.state_dict``); ``footprint`` counts their bytes from it.
STATE_ARRAYS = (
    ("kin", "disk", (N_KIN,), np.float64),
    ("evr", "disk", (N_EVR,), np.int32),
    ("tlast", "tc", (), np.float64),
    ("tv", "moments", (), np.float64),
    ("nl", "disk", (LIST_CAPACITY,), np.int32),
    ("cell_of", "disk", (), np.int32),
    ("slot", "disk", (), np.int32),
    ("cell_n", "cell", (), np.int32),
    ("cell_list", "cell", (CELL_CAPACITY,), np.int32),
    ("cell_smax", "cell", (), np.float64),
    ("acc", N_ACC, (), np.float64),
    ("ctr", N_CTR, (), np.int64),
    ("rng", 4, (), np.uint64),
)

#: The simulation state the kernels read and write, one object instead of thirty arguments.
#: ``HardDiskSystem`` owns the arrays and packs them (``HardDiskSystem.state``); numba compiles
#: a named tuple to a plain struct, so a field costs what the array argument cost before.
#: The kernels read arrays as ``st.name[...]`` and never bind them to local names: numba keeps
#: a locally bound array alive by reference counting, which inside the inlined event loop cost
#: about 20 % of the speed (measured); a field access costs nothing.
#: Per-disk rows, so that reading a neighbour touches one cache line rather than one per quantity:
#: ``kin`` (N x 8 float64, columns K_*) position and velocity at the disk's own clock, the clock,
#: list centre and shell half-width; ``evr`` (N x 8 int32, columns R_*) predicted partner and its
#: trajectory counter at prediction, the disk's trajectory counter and its value at the last
#: rebuild (how many collisions the shell lasted, ``history_shell``), list length, event kind and
#: direction (shell side / wall). ``tlast`` last collision (TC model), ``tv`` start of the current
#: flight (Helfand moment), ``nl`` neighbour lists.
#: Calendar: 8-ary tree of times ``tree_t`` (``tree_layout``): its levels start at
#: ``tree_off`` (leaves first, root last at 0), the leaves at ``P`` = ``tree_off[0]``.
#: Grid of list centres: ``cell_of``, ``slot`` (index in the cell), ``cell_n``, ``cell_list``,
#: ``cell_smax`` (upper bound of the members' shells), ``ncx`` x ``ncy`` cells. ``prm``
#: parameters (P_*), ``acc`` accumulators (A_*), ``ctr`` counters (C_*), ``rng`` wall random numbers.
#: The arrays that carry the run (``STATE_ARRAYS``) come first; the rest is rebuilt from N, the
#: box and the parameters (of the tree, a checkpoint keeps the leaves).
State = namedtuple("State", tuple(a[0] for a in STATE_ARRAYS)
                   + ("tree_t", "tree_off", "P", "ncx", "ncy", "prm", "pair_scratch"))


def tree_layout(n):
    """Level offsets and size of the 8-ary event tree over n leaves.

    Level 0 holds the n leaves, level l + 1 one node per 8 nodes of level l, up to a single
    root. Every level is padded to a multiple of 8 (padding holds inf), and the levels are
    stored from the root down (root at 0, leaves last), each at a multiple of 8, so that in a
    64-byte aligned array the 8 children of a node fill one cache line.
    Returns (offsets from the leaves up as an int64 array, total length).
    """
    counts = [max(int(n), 1)]
    while counts[-1] > 1:
        counts.append(-(-counts[-1] // 8))
    sizes = [-(-c // 8) * 8 for c in counts]
    offsets = np.zeros(len(counts), dtype=np.int64)
    for lev in range(len(counts) - 2, -1, -1):
        offsets[lev] = offsets[lev + 1] + sizes[lev + 1]
    return offsets, int(offsets[0] + sizes[0])


def tree_fill(tree_t, offsets, n):
    """Set every node above the leaves (``tree_t[offsets[0]:][:n]``) to its children's minimum,
    and the padding to inf (after the leaves were written directly, e.g. from a checkpoint)."""
    tree_t[offsets[0] + n:] = INF
    count = n
    for lev in range(1, len(offsets)):
        groups = -(-count // 8)
        below = tree_t[offsets[lev - 1]:offsets[lev - 1] + 8 * groups].reshape(groups, 8)
        tree_t[offsets[lev]:offsets[lev] + 8 * (-(-groups // 8))] = INF
        tree_t[offsets[lev]:offsets[lev] + groups] = below.min(axis=1)
        count = groups


@nb.njit(cache=True, inline="always", error_model="numpy")
def _min2(a, b):
    return a if a < b else b


@nb.njit(cache=True, inline="always", error_model="numpy")
def _min8(st, first):
    """The smallest of tree_t[first:first + 8], as a tree of pairwise minima (a chain of seven
    dependent minima is twice as slow)."""
    a = _min2(st.tree_t[first], st.tree_t[first + 1])
    b = _min2(st.tree_t[first + 2], st.tree_t[first + 3])
    c = _min2(st.tree_t[first + 4], st.tree_t[first + 5])
    d = _min2(st.tree_t[first + 6], st.tree_t[first + 7])
    return _min2(_min2(a, b), _min2(c, d))


@nb.njit(cache=True, inline="always", error_model="numpy")
def tree_set(st, p, t):
    """Give particle p the event time t and restore the minima above its leaf.

    An earlier time lowers each minimum above it until one is already no later; a later one
    rescans the 8 children (one cache line) of each node whose minimum it was.
    """
    node = st.P + p
    old = st.tree_t[node]
    st.tree_t[node] = t
    k = p
    if t <= old:
        for lev in range(1, st.tree_off.shape[0]):
            k >>= 3
            node = st.tree_off[lev] + k
            if st.tree_t[node] <= t:
                return
            st.tree_t[node] = t
        return
    for lev in range(1, st.tree_off.shape[0]):
        first = st.tree_off[lev - 1] + ((k >> 3) << 3)
        k >>= 3
        node = st.tree_off[lev] + k
        was = st.tree_t[node]
        if old > was:
            return  # the changed child was not this node's minimum
        m = _min8(st, first)
        if m == was:
            return
        st.tree_t[node] = m
        old = was


@nb.njit(cache=True, inline="always", error_model="numpy")
def tree_remove_pair(st, i, j):
    """Take particles i and j out of the tree (their leaves become inf) and restore the minima above.

    The two climbs run side by side, each node's 8 children rescanned, until a level where neither
    node changes; where the two paths have met both compute the same node, so the climbs need no
    branch on where they meet (i and j are neighbours, and in spatial order their paths soon meet).
    """
    st.tree_t[st.P + i] = INF
    st.tree_t[st.P + j] = INF
    ki = i
    kj = j
    for lev in range(1, st.tree_off.shape[0]):
        fi = st.tree_off[lev - 1] + ((ki >> 3) << 3)
        fj = st.tree_off[lev - 1] + ((kj >> 3) << 3)
        ki >>= 3
        kj >>= 3
        ni = st.tree_off[lev] + ki
        nj = st.tree_off[lev] + kj
        wi = st.tree_t[ni]
        wj = st.tree_t[nj]
        mi = _min8(st, fi)
        mj = _min8(st, fj)
        st.tree_t[ni] = mi
        st.tree_t[nj] = mj
        if mi == wi and mj == wj:
            return


@nb.njit(cache=True, inline="always", error_model="numpy")
def tree_first(st, t):
    """The particle whose event time is the root's t: the lowest index among equal times."""
    k = 0
    for lev in range(st.tree_off.shape[0] - 1, 0, -1):
        first = st.tree_off[lev - 1] + 8 * k
        # the first child holding t, without a branch per child: which child it is cannot be
        # predicted, and a mispredicted branch per level cost ~6 % at N = 1000
        c = 7
        for q in range(6, -1, -1):
            c = q if st.tree_t[first + q] == t else c
        k = 8 * k + c
    return k


@nb.njit(cache=True, inline="always", error_model="numpy")
def advance(i, t, st, grav):
    """Move particle i along its trajectory to time t (its own clock becomes t)."""
    dt = t - st.kin[i, K_TL]
    st.kin[i, K_X] += st.kin[i, K_VX] * dt
    if grav:
        g = st.prm[P_G]
        st.kin[i, K_Y] += (st.kin[i, K_VY] - 0.5 * g * dt) * dt
        st.kin[i, K_VY] -= g * dt
    else:
        st.kin[i, K_Y] += st.kin[i, K_VY] * dt
    st.kin[i, K_TL] = t


@nb.njit(cache=True, inline="always", error_model="numpy")
def close_flight(k, t, st):
    """Add particle k's finished straight flight (tv[k] .. t) to the kinetic moments (energy, momentum)."""
    vx, vy = st.kin[k, K_VX], st.kin[k, K_VY]
    e = 0.5 * (vx * vx + vy * vy)
    dt = t - st.tv[k]
    st.acc[A_HELFAND_KIN_X] += e * vx * dt
    st.acc[A_HELFAND_KIN_Y] += e * vy * dt
    st.acc[A_SHEAR_KIN_XY] += vx * vy * dt
    st.acc[A_SHEAR_KIN_D] += 0.5 * (vx * vx - vy * vy) * dt
    st.tv[k] = t


@nb.njit(cache=True, inline="always", error_model="numpy")
def min_image(d, L, periodic):
    if periodic:
        if d > 0.5 * L:
            return d - L
        if d < -0.5 * L:
            return d + L
    return d


@nb.njit(cache=True, inline="always", error_model="numpy")
def wrap_into_box(v, L):
    """A coordinate that has crossed a periodic edge (by less than L) back into [0, L)."""
    if v >= L:
        return v - L
    if v < 0.0:
        return v + L
    return v


@nb.njit(cache=True, inline="always", error_model="numpy")
def axis_cell(k, n, periodic):
    """Cell k along an axis of n cells, wrapped if the axis is periodic; -1 beyond a wall."""
    if k < 0 or k >= n:
        if not periodic:
            return -1
        return (k + n) % n
    return k


@nb.njit(cache=True, inline="always", error_model="numpy")
def cell_around(c, o, ncx, ncy, perx, pery):
    """The o-th (0..8) cell of the 3 x 3 block centred on cell c; -1 where it lies beyond a wall."""
    kx = axis_cell(c % ncx + o % 3 - 1, ncx, perx)
    ky = axis_cell(c // ncx + o // 3 - 1, ncy, pery)
    if kx < 0 or ky < 0:
        return -1
    return ky * ncx + kx


@nb.njit(cache=True, inline="always", error_model="numpy")
def prefetch_neighbours(i, st):
    """Start loading the rows that predicting i will read: each neighbour's kinematics and tree leaf,
    and its event record, which an offer writes and the chosen partner's counter is read from."""
    for q in range(st.evr[i, R_NL_N]):
        j = st.nl[i, q]
        prefetch(st.kin, j)
        prefetch(st.tree_t, st.P + j)
        prefetch(st.evr, j)


@nb.njit(cache=True, inline="always", error_model="numpy")
def prefetch_event_rows(k, st):
    """Start loading what processing k's event will read beyond k's own rows: its neighbours' rows
    and, for a pair event, the partner's rows and list."""
    if st.evr[k, R_KIND] == EV_PAIR:
        p = st.evr[k, R_P]
        prefetch(st.nl, p)
        prefetch(st.kin, p)
        prefetch(st.evr, p)
    prefetch_neighbours(k, st)


@nb.njit(cache=True, inline="always", error_model="numpy")
def predict(i, tnow, st, perx, pery, grav, hidden, t_hidden):
    """Predict particle i's next event (i is at time tnow) and offer pair events to its neighbours.

    ``hidden`` (or -1): a neighbour whose leaf was taken out of the tree (set to inf) before its own
    prediction; the rules read its event time as ``t_hidden``, the time it had, so the predictions
    are those of a tree that still held it.

    Returns the earliest event time written to any leaf (i's own and the offers to neighbours)."""
    Lx = st.prm[P_LX]
    Ly = st.prm[P_LY]
    g = st.prm[P_G]
    s = st.kin[i, K_SH]
    cxi = st.kin[i, K_CX]
    # where the list centre is now (the shell frame moves with velocity W along y)
    w = st.prm[P_FRAME_W]
    cyi = st.kin[i, K_CY] + (st.prm[P_FRAME_D] + w * tnow)
    xi = st.kin[i, K_X]
    yi = st.kin[i, K_Y]
    vxi = st.kin[i, K_VX]
    vyi = st.kin[i, K_VY]

    # leaving the shell around the list centre: the disk of radius s in straight flight, the
    # square of half-width s under gravity (x: straight line, y: parabola)
    bkind = EV_SHELL
    if not grav:
        best = round_exit(xi - cxi, yi - cyi, vxi, vyi, s)
        bdir = -1
    else:
        best, bdir = linear_exit(xi, vxi, cxi - s, cxi + s)
        # relative to the moving shell: the same parabola, with velocity vy - W
        t_up = rise_time(cyi + s - yi, vyi - w, g)
        if t_up < INF:
            ty = t_up
            sy = 3
        else:
            ty = fall_time(yi - (cyi - s), vyi - w, g)
            sy = 2
        if ty < best:
            best = ty
            bdir = sy
    bp = -1

    # walls: a wall beyond the shell box cannot be reached before the shell exit, so only
    # particles whose shell box reaches within WALL_MARGIN of a wall pay for its (parabolic) root
    if not perx:
        near_lo = cxi - s <= 0.5 + WALL_MARGIN
        near_hi = cxi + s >= Lx - 0.5 - WALL_MARGIN
        if near_lo or near_hi:
            tw, side = linear_exit(xi, vxi, 0.5, Lx - 0.5)
            if side >= 0 and tw <= best:
                best = tw
                bkind = EV_WALL
                bdir = side
    if not pery:
        # the shell box's lowest and highest reach before the shell exit (it moves with the frame)
        drift = w * best if w != 0.0 else 0.0
        near_lo = cyi + min(drift, 0.0) - s <= 0.5 + WALL_MARGIN
        near_hi = cyi + max(drift, 0.0) + s >= Ly - 0.5 - WALL_MARGIN
        if grav:
            if near_lo:
                tw = fall_time(yi - 0.5, vyi, g)
                if tw <= best:
                    best = tw
                    bkind = EV_WALL
                    bdir = 2
            if near_hi:
                tw = rise_time(Ly - 0.5 - yi, vyi, g)
                if tw <= best:
                    best = tw
                    bkind = EV_WALL
                    bdir = 3
        elif near_lo or near_hi:
            tw, side = linear_exit(yi, vyi, 0.5, Ly - 0.5)
            if side >= 0 and tw <= best:
                best = tw
                bkind = EV_WALL
                bdir = 2 + side

    P = st.P
    for q in range(st.evr[i, R_NL_N]):
        j = st.nl[i, q]
        dtj = tnow - st.kin[j, K_TL]
        if grav:
            vyj = st.kin[j, K_VY] - g * dtj
            yj = st.kin[j, K_Y] + (st.kin[j, K_VY] - 0.5 * g * dtj) * dtj
        else:
            vyj = st.kin[j, K_VY]
            yj = st.kin[j, K_Y] + vyj * dtj
        xj = st.kin[j, K_X] + st.kin[j, K_VX] * dtj
        dx = min_image(xj - xi, Lx, perx)
        dy = min_image(yj - yi, Ly, pery)
        dt, meet = pair_time_flat(dx, dy, st.kin[j, K_VX] - vxi, vyj - vyi)
        tc = tnow + dt
        # a pair later than j's own next event is not i's to keep: j pops first and, whatever
        # it does, predicts again and offers the pair anew (the event would only go stale)
        tj = st.tree_t[P + j]
        tj = t_hidden if j == hidden else tj
        offer = min(meet, tj - tc)  # > 0: they meet, before j's own next event
        take = min(offer, best - dt) > 0.0
        best = dt if take else best
        bkind = EV_PAIR if take else bkind
        bp = j if take else bp
        st.pair_scratch[0, q] = tc
        st.pair_scratch[1, q] = offer

    # ... and j need not hear of a pair later than i's own next event: i pops first and offers it
    # anew if it still stands (an offer made now would go stale whenever i's trajectory changes)
    # (tc <= tnow + best exactly when tc < the next float above it: one test, one branch)
    tb_up = np.nextafter(tnow + best, INF)
    written = tnow + best
    for q in range(st.evr[i, R_NL_N]):
        tc = st.pair_scratch[0, q]
        if min(st.pair_scratch[1, q], tb_up - tc) > 0.0:
            written = min(written, tc)
            j = st.nl[i, q]
            st.evr[j, R_KIND] = EV_PAIR
            st.evr[j, R_P] = i
            st.evr[j, R_PC] = st.evr[i, R_CNT]
            tree_set(st, j, tc)

    if bkind == EV_PAIR:
        st.evr[i, R_P] = bp
        st.evr[i, R_PC] = st.evr[bp, R_CNT]
    else:
        st.evr[i, R_P] = -1
    st.evr[i, R_KIND] = bkind
    st.evr[i, R_DIR] = bdir
    tree_set(st, i, tnow + best)
    return written


@nb.njit(cache=True, inline="always", error_model="numpy")
def cell_index(cx, cy, ncx, ncy, wx, wy):
    kx = min(max(int(cx / wx), 0), ncx - 1)
    ky = min(max(int(cy / wy), 0), ncy - 1)
    return ky * ncx + kx


@nb.njit(cache=True, inline="always", error_model="numpy")
def _gap(o, f, w):
    """Distance along one axis from a point at offset f inside its cell (width w) to the cell o cells away."""
    if o > 0:
        return o * w - f
    if o < 0:
        return f + (-o - 1) * w
    return 0.0


@nb.njit(cache=True, error_model="numpy")
def link_neighbours(i, st, perx, pery, grav, only_higher):
    """Add to both lists every j that can touch i before one of them leaves its shell: for round
    shells (straight flights) |c_i - c_j| < 1 + s_i + s_j; for square ones (``grav``) c_j - c_i
    within one diameter of the square of half-width S = s_i + s_j, that is
    max(|dx| - S, 0)^2 + max(|dy| - S, 0)^2 < 1.

    The cells are at least as wide as the base list radius; with larger shells the search
    reaches two cells out, and a cell is skipped when even its largest shell (``cell_smax``,
    an upper bound) cannot bring any of its centres within reach of c_i.
    ``only_higher``: add only j > i (used once for all particles at start-up).
    Returns False if a list overflows.
    """
    ncx, ncy = st.ncx, st.ncy
    Lx = st.prm[P_LX]
    Ly = st.prm[P_LY]
    wx = st.prm[P_WX]
    wy = st.prm[P_WY]
    si = st.kin[i, K_SH]
    # the circle of radius 1 + S and the rounded square of half-width S lie within 1 + S of c_i
    # along each axis
    reach = 1.0 + (si + st.prm[P_SHELL_INUSE])
    mx = 1 if reach <= wx else 2
    my = 1 if reach <= wy else 2
    cap = st.nl.shape[1]
    c = st.cell_of[i]
    kx0 = c % ncx
    ky0 = c // ncx
    fx = min(max(st.kin[i, K_CX] - kx0 * wx, 0.0), wx)
    fy = min(max(st.kin[i, K_CY] - st.prm[P_GRID_Y0] - ky0 * wy, 0.0), wy)
    # only the cells that the square of half-width ``reach`` around c_i overlaps; the cells
    # left out hold no partner, so the lists (and their order) are those of the full block
    ox_lo = max(int(np.floor((fx - reach) / wx)), -mx)
    ox_hi = min(int(np.floor((fx + reach) / wx)), mx)
    oy_lo = max(int(np.floor((fy - reach) / wy)), -my)
    oy_hi = min(int(np.floor((fy + reach) / wy)), my)
    for oy in range(oy_lo, oy_hi + 1):
        ky = axis_cell(ky0 + oy, ncy, pery)
        if ky < 0:
            continue
        gy = _gap(oy, fy, wy)
        for ox in range(ox_lo, ox_hi + 1):
            kx = axis_cell(kx0 + ox, ncx, perx)
            if kx < 0:
                continue
            cc = ky * ncx + kx
            gx = _gap(ox, fx, wx)
            if grav:
                sc = si + st.cell_smax[cc]
                ex = max(gx - sc, 0.0)
                ey = max(gy - sc, 0.0)
                if ex * ex + ey * ey >= 1.0:
                    continue
            else:
                rc = 1.0 + (si + st.cell_smax[cc])
                if gx * gx + gy * gy >= rc * rc:
                    continue
            for q in range(st.cell_n[cc]):
                j = st.cell_list[cc, q]
                if j == i or (only_higher and j < i):
                    continue
                dx = min_image(st.kin[j, K_CX] - st.kin[i, K_CX], Lx, perx)
                dy = min_image(st.kin[j, K_CY] - st.kin[i, K_CY], Ly, pery)
                if grav:
                    sp = si + st.kin[j, K_SH]
                    ex = max(abs(dx) - sp, 0.0)
                    ey = max(abs(dy) - sp, 0.0)
                    near = ex * ex + ey * ey < 1.0
                else:
                    r = 1.0 + (si + st.kin[j, K_SH])
                    near = dx * dx + dy * dy < r * r
                if near:
                    if st.evr[i, R_NL_N] >= cap or st.evr[j, R_NL_N] >= cap:
                        return False
                    st.nl[i, st.evr[i, R_NL_N]] = j
                    st.evr[i, R_NL_N] += 1
                    st.nl[j, st.evr[j, R_NL_N]] = i
                    st.evr[j, R_NL_N] += 1
    return True


@nb.njit(cache=True, inline="always", error_model="numpy")
def choose_shell(c, st, perx, pery):
    """Shell half-width for a list centre in cell c, from the number density of list centres
    in the 3 x 3 cells around it.

    The shell trades rebuilds against list length: a particle rebuilds its list about once
    per s of travel, and its list holds about n pi (1 + 2 k s)^2 particles. The shell is the
    one whose list would hold ``P_LIST_TARGET`` particles, between the base width and
    ``P_SHELL_MAX`` (where the default target leaves which densities: ``system.SHELL_LIST_TARGET``).
    In a crystal the lists stay at the nearest neighbours, so a wider shell costs nothing; in a
    dilute gas a particle would otherwise cross many shells per free path.
    """
    s0 = st.prm[P_SHELL]
    smax = st.prm[P_SHELL_MAX]
    if smax <= s0:
        return s0
    count = 0
    ncell = 0
    # the cell's row and column once: an integer division per cell of the block cost more than
    # the rest of the rule
    kx0 = c % st.ncx
    ky0 = c // st.ncx
    for oy in range(-1, 2):
        ky = axis_cell(ky0 + oy, st.ncy, pery)
        if ky < 0:
            continue
        for ox in range(-1, 2):
            kx = axis_cell(kx0 + ox, st.ncx, perx)
            if kx < 0:
                continue
            count += st.cell_n[ky * st.ncx + kx]
            ncell += 1
    n = count / (ncell * st.prm[P_WX] * st.prm[P_WY])
    if n <= 0.0:
        return smax
    s = (np.sqrt(st.prm[P_LIST_TARGET] / (np.pi * n)) - 1.0) / (2.0 * st.prm[P_SHELL_K])
    return min(max(s, s0), smax)


@nb.njit(cache=True, inline="always", error_model="numpy")
def history_shell(i, st):
    """Shell half-width for particle i's next list, from how long its last one lasted.

    A particle whose shell lasted only a few trajectory changes (a mobile fluid particle,
    which drifts out of a narrow shell every few collisions) gets a wider one, and one whose
    shell lasted many (a particle rattling in its cage in a solid) a narrower one, one step of
    1.25x at a time between the base width and ``P_HIST_SHELL_MAX``. The rebuild takes the
    wider of this shell and the density rule's, so in a solid, whose particles do not leave
    their shells, the history never widens one.
    """
    s0 = st.prm[P_SHELL]
    smax = st.prm[P_HIST_SHELL_MAX]
    s = st.kin[i, K_SH]
    if smax <= s0:
        return s0
    k = st.evr[i, R_CNT] - st.evr[i, R_CNT_RB]
    if k < st.prm[P_HIST_FEW]:
        s = s * 1.25
    elif k > st.prm[P_HIST_MANY]:
        s = s / 1.25
    return min(max(s, s0), smax)


@nb.njit(cache=True, inline="always", error_model="numpy")
def move_to_cell(i, nc, st):
    """File particle i's list centre under cell nc (from its old cell); returns an error code or 0."""
    c = st.cell_of[i]
    if nc == c:
        return 0
    sl = st.slot[i]
    last = st.cell_list[c, st.cell_n[c] - 1]
    st.cell_list[c, sl] = last
    st.slot[last] = sl
    st.cell_n[c] -= 1
    if st.cell_n[nc] >= st.cell_list.shape[1]:
        return ERR_CELL_FULL
    st.cell_list[nc, st.cell_n[nc]] = i
    st.slot[i] = st.cell_n[nc]
    st.cell_n[nc] += 1
    st.cell_of[i] = nc
    return 0


@nb.njit(cache=True, inline="always", error_model="numpy")
def centre_list(i, st, perx, pery):
    """Put particle i's list centre at its position, first brought back into the box across a
    periodic edge it may have crossed since its last rebuild (or the grid would file it in the
    wrong cell)."""
    if perx:
        st.kin[i, K_X] = wrap_into_box(st.kin[i, K_X], st.prm[P_LX])
    if pery:
        st.kin[i, K_Y] = wrap_into_box(st.kin[i, K_Y], st.prm[P_LY])
    st.kin[i, K_CX] = st.kin[i, K_X]
    # list centres are kept in the shell frame, which moves by D(t) along y (0 without one)
    st.kin[i, K_CY] = st.kin[i, K_Y] - (st.prm[P_FRAME_D] + st.prm[P_FRAME_W] * st.kin[i, K_TL])


@nb.njit(cache=True, inline="always", error_model="numpy")
def unlink(i, st):
    """Take i out of its neighbours' lists and empty its own."""
    for q in range(st.evr[i, R_NL_N]):
        j = st.nl[i, q]
        n = st.evr[j, R_NL_N]
        for k in range(n):
            if st.nl[j, k] == i:
                st.nl[j, k] = st.nl[j, n - 1]
                st.evr[j, R_NL_N] = n - 1
                break
    st.evr[i, R_NL_N] = 0


@nb.njit(cache=True, inline="always", error_model="numpy")
def rebuild(i, st, perx, pery, grav):
    """Shell-exit event: new list centre at i's position, a new shell, new neighbour lists;
    returns an error code or 0."""
    unlink(i, st)
    centre_list(i, st, perx, pery)
    nc = cell_index(st.kin[i, K_CX], st.kin[i, K_CY] - st.prm[P_GRID_Y0], st.ncx, st.ncy, st.prm[P_WX], st.prm[P_WY])
    err = move_to_cell(i, nc, st)
    if err != 0:
        return err
    st.kin[i, K_SH] = max(choose_shell(nc, st, perx, pery), history_shell(i, st))
    st.evr[i, R_CNT_RB] = st.evr[i, R_CNT]
    # the bound only grows between full rebuilds (a stale bound costs a look, never a pair)
    if st.kin[i, K_SH] > st.cell_smax[nc]:
        st.cell_smax[nc] = st.kin[i, K_SH]
    if st.kin[i, K_SH] > st.prm[P_SHELL_INUSE]:
        st.prm[P_SHELL_INUSE] = st.kin[i, K_SH]
    if not link_neighbours(i, st, perx, pery, grav, False):
        if st.kin[i, K_SH] <= st.prm[P_SHELL]:
            return ERR_LIST_FULL
        # a wide shell where the lists are full: undo the partial list, retry with the base shell
        unlink(i, st)
        st.kin[i, K_SH] = st.prm[P_SHELL]
        if not link_neighbours(i, st, perx, pery, grav, False):
            return ERR_LIST_FULL
    return 0


@nb.njit(cache=True, inline="always", error_model="numpy")
def tc_restitution(i, j, t, st):
    """The TC model's restitution for the pair (i, j) colliding at t: elastic when either
    collided less than t_c ago (that is what stops inelastic collapse); r otherwise.
    Records t as the last collision of both."""
    rr = st.prm[P_R]
    if t - st.tlast[i] < st.prm[P_TC] or t - st.tlast[j] < st.prm[P_TC]:
        rr = 1.0
        st.ctr[C_TC_ELASTIC] += 1
    st.tlast[i] = t
    st.tlast[j] = t
    return rr


@nb.njit(cache=True, inline="always", error_model="numpy")
def pair_event(i, j, t, st, perx, pery, grav, tcon):
    """Collide i (already at t) with j at time t; both trajectories count as changed.

    A pair overlapping by round-off and receding is left alone (no momentum exchange).
    """
    advance(j, t, st, grav)
    dx = min_image(st.kin[j, K_X] - st.kin[i, K_X], st.prm[P_LX], perx)
    dy = min_image(st.kin[j, K_Y] - st.kin[i, K_Y], st.prm[P_LY], pery)
    inv = 1.0 / np.sqrt(dx * dx + dy * dy)
    nx = dx * inv
    ny = dy * inv
    # the sign test is pair_time's own (d . dv), so a pair predicted to touch now, overlapping
    # by round-off and approaching by round-off, collides instead of being re-predicted
    # at the same instant for ever (a hang seen in inelastic collapse)
    vn = ((st.kin[j, K_VX] - st.kin[i, K_VX]) * dx + (st.kin[j, K_VY] - st.kin[i, K_VY]) * dy) * inv
    if vn < 0.0:
        rr = tc_restitution(i, j, t, st) if tcon else st.prm[P_R]
        a = 0.5 * (1.0 + rr) * vn
        mom = st.prm[P_MOMENTS] > 0.0
        e_i = 0.0
        if mom:
            close_flight(i, t, st)
            close_flight(j, t, st)
            e_i = 0.5 * (st.kin[i, K_VX] * st.kin[i, K_VX] + st.kin[i, K_VY] * st.kin[i, K_VY])
        st.kin[i, K_VX] += a * nx
        st.kin[i, K_VY] += a * ny
        st.kin[j, K_VX] -= a * nx
        st.kin[j, K_VY] -= a * ny
        st.acc[A_DISSIPATED] += 0.25 * (1.0 - rr * rr) * vn * vn
        if mom:
            # r_i - r_j = -(dx, dy); dp_i = a (nx, ny)
            st.acc[A_VIRIAL_XX] -= dx * a * nx
            st.acc[A_VIRIAL_YY] -= dy * a * ny
            st.acc[A_VIRIAL_XY] -= dx * a * ny
            de_i = 0.5 * (st.kin[i, K_VX] * st.kin[i, K_VX] + st.kin[i, K_VY] * st.kin[i, K_VY]) - e_i
            st.acc[A_HELFAND_COL_X] -= dx * de_i
            st.acc[A_HELFAND_COL_Y] -= dy * de_i
        st.ctr[C_PAIR] += 1
    st.evr[i, R_CNT] += 1
    st.evr[j, R_CNT] += 1


@nb.njit(cache=True, inline="always", error_model="numpy")
def wall_event(i, t, st):
    """Particle i (at t) meets wall ev_dir[i]: mirrored (elastic) or re-emitted with a
    normal speed from the flux-weighted Maxwellian of the wall's temperature (thermal;
    ``P_RESAMPLE``: the tangential velocity redrawn too). ``P_WALL_KIND``: the four walls' kinds."""
    w = st.evr[i, R_DIR]
    wk = int(st.prm[P_WALL_KIND + w])
    mom = st.prm[P_MOMENTS] > 0.0
    # normal points into the gas; v_n < 0 means moving into the wall
    sign = 1.0 if (w == 0 or w == 2) else -1.0
    if w < 2:
        vn = sign * st.kin[i, K_VX]
        vt = st.kin[i, K_VY]
    else:
        vn = sign * st.kin[i, K_VY]
        vt = st.kin[i, K_VX]
    e_before = 0.5 * (vn * vn + vt * vt)
    if mom:
        close_flight(i, t, st)
    if wk == WALL_THERMAL:
        tw = st.prm[P_TW + w]
        vn_new = np.sqrt(-2.0 * tw * np.log(uniform_open0(st.rng)))
        if st.prm[P_RESAMPLE] > 0.0:
            vt = np.sqrt(tw) * normal(st.rng)
    else:
        vn_new = -vn
    if vn_new < 0.0:
        vn_new = -vn_new
    st.acc[A_IMPULSE + w] += vn_new - vn
    st.acc[A_WALL_ENERGY + w] += 0.5 * (vn_new * vn_new + vt * vt) - e_before
    if w < 2:
        st.kin[i, K_VX] = sign * vn_new
        st.kin[i, K_VY] = vt
    else:
        st.kin[i, K_VY] = sign * vn_new
        st.kin[i, K_VX] = vt
    st.evr[i, R_CNT] += 1


@nb.njit(cache=True, error_model="numpy")
def build_cells(st):
    """File every list centre under its cell; returns False if a cell overflows."""
    st.cell_n[:] = 0
    cap = st.cell_list.shape[1]
    for i in range(st.kin.shape[0]):
        c = cell_index(st.kin[i, K_CX], st.kin[i, K_CY] - st.prm[P_GRID_Y0], st.ncx, st.ncy, st.prm[P_WX], st.prm[P_WY])
        if st.cell_n[c] >= cap:
            return False
        st.cell_list[c, st.cell_n[c]] = i
        st.slot[i] = st.cell_n[c]
        st.cell_n[c] += 1
        st.cell_of[i] = c
    return True


@nb.njit(cache=True, error_model="numpy")
def latest_clock(tl):
    """The latest particle clock, the time of the last event processed (a plain loop: numpy's
    max between two chunks of the event loop, with its 512-bit vector instructions, slowed
    the next chunk by up to 25 % on an AVX-512 Xeon; measured at N = 1000)."""
    m = -INF
    for k in range(tl.shape[0]):
        if tl[k] > m:
            m = tl[k]
    return m


@nb.njit(cache=True, error_model="numpy")
def sync_all(t, st, grav):
    """Advance every particle's own clock to t (trajectories unchanged)."""
    for i in range(st.kin.shape[0]):
        advance(i, t, st, grav)


@nb.njit(cache=True, inline="always", error_model="numpy")
def _shift(a, t):
    for k in range(a.shape[0]):
        a[k] -= t


@nb.njit(cache=True, error_model="numpy")
def rebase(t, st):
    """Shift the time origin to t, keeping relative times (bounded round-off in long runs)."""
    st.prm[P_FRAME_D] += st.prm[P_FRAME_W] * t
    for k in range(st.kin.shape[0]):
        st.kin[k, K_TL] -= t
    _shift(st.tv, t)
    _shift(st.tree_t, t)
    _shift(st.tlast, t)


@nb.njit(cache=True, error_model="numpy")
def predict_all(tnow, st, perx, pery, grav):
    """Every particle's event afresh at local time tnow, lists kept."""
    st.tree_t[:] = INF
    for i in range(st.kin.shape[0]):
        predict(i, tnow, st, perx, pery, grav, -1, INF)


@nb.njit(cache=True, error_model="numpy")
def init_events(tnow, st, perx, pery, grav):
    """List centres at the current positions, shells, all neighbour lists, all events. Returns an error code or 0."""
    n = st.kin.shape[0]
    for i in range(n):
        centre_list(i, st, perx, pery)
        st.evr[i, R_NL_N] = 0
    if not build_cells(st):
        return ERR_CELL_FULL
    st.cell_smax[:] = 0.0
    st.prm[P_SHELL_INUSE] = st.prm[P_SHELL]
    for i in range(n):
        c = st.cell_of[i]
        # a shell widened by the rebuild history survives a renumbering
        st.kin[i, K_SH] = max(choose_shell(c, st, perx, pery), min(st.kin[i, K_SH], st.prm[P_HIST_SHELL_MAX]))
        if st.kin[i, K_SH] > st.cell_smax[c]:
            st.cell_smax[c] = st.kin[i, K_SH]
        if st.kin[i, K_SH] > st.prm[P_SHELL_INUSE]:
            st.prm[P_SHELL_INUSE] = st.kin[i, K_SH]
    for i in range(n):
        if not link_neighbours(i, st, perx, pery, grav, True):
            return ERR_LIST_FULL
    predict_all(tnow, st, perx, pery, grav)
    return 0


def make_kernels(perx, pery, grav, tc_on):
    """Compile (or load from cache) the kernels for one combination of periodic directions,
    gravity and the TC model; the walls' kinds and the transport moments are switches in ``prm``
    (``P_WALL_KIND``, ``P_RESAMPLE``, ``P_MOMENTS``). Returns init_events(tnow, st), run(t_stop,
    max_pair, st) and repredict(st), each taking the ``State`` st.
    """
    perx = bool(perx)
    pery = bool(pery)
    grav = bool(grav)
    tcon = bool(tc_on)

    @nb.njit(cache=True, error_model="numpy")
    def run(t_stop, max_pair, st):
        """Process events up to time t_stop or until ctr[C_PAIR] reaches max_pair.

        Particles are left at their own clocks. Returns a status code.
        """
        tprev = -INF
        look = st.prm[P_LOOKAHEAD] > 0.0
        nx = -1
        t_nx = INF
        t_written = -INF
        while True:
            t = st.tree_t[0]
            if t > t_stop or t == INF:
                return ST_TIME
            if st.ctr[C_PAIR] >= max_pair:
                return ST_COLLISIONS
            if not (t == t):
                st.ctr[C_ERROR] = ERR_NAN
                return ERR_NAN
            if t < tprev:
                st.ctr[C_ERROR] = ERR_BACKWARDS
                return ERR_BACKWARDS
            # the look-ahead's guess stands, with no descent, when the root still holds its time
            # and every leaf the predictions wrote is later (they only lower leaves: an offer at
            # exactly t_nx could be a lower index of equal time, so then the descent decides)
            if nx >= 0 and t == t_nx and t_written > t:
                i = nx
            else:
                i = tree_first(st, t)
            prefetch(st.nl, i)
            tprev = t
            st.ctr[C_EVENTS] += 1
            kind = st.evr[i, R_KIND]
            advance(i, t, st, grav)
            # every event ends with new predictions for i and, after a real collision, its partner j;
            # one call site keeps the inlined predict (and the compile time) single
            j = -1
            nx = -1
            t_written = INF
            if kind == EV_PAIR:
                j = st.evr[i, R_P]
                if st.evr[j, R_CNT] != st.evr[i, R_PC]:
                    st.ctr[C_STALE] += 1  # j has moved on since the prediction: re-predict i alone
                    j = -1
                    prefetch_neighbours(i, st)
                else:
                    # the rows both predictions read load while the collision is computed
                    prefetch(st.nl, j)
                    prefetch_neighbours(i, st)
                    prefetch_neighbours(j, st)
                    if look:
                        # ... and, in a system larger than the cache, so do the next event's: the pair
                        # leaves the tree (their predictions put them back; i's reads j's old time t,
                        # ``predict``'s hidden) and the root holds the event that follows, unless the
                        # predictions bring one earlier (rare in a large system: this is a guess)
                        tree_remove_pair(st, i, j)
                        t_nx = st.tree_t[0]
                        if t_nx < INF:
                            nx = tree_first(st, t_nx)
                            prefetch(st.kin, nx)
                            prefetch(st.evr, nx)
                            prefetch(st.nl, nx)
                    pair_event(i, j, t, st, perx, pery, grav, tcon)
            elif kind == EV_SHELL:
                st.ctr[C_REBUILD] += 1
                err = rebuild(i, st, perx, pery, grav)
                if err != 0:
                    st.ctr[C_ERROR] = err
                    return err
            elif not (perx and pery):
                # (compiled only where there are walls: in a periodic box the dead wall code, random
                # numbers and all, changed the event loop's compiled layout and cost a few per cent)
                st.ctr[C_WALL] += 1
                wall_event(i, t, st)
            for q in range(2):
                k = i if q == 0 else j
                if k < 0:
                    break
                written = predict(k, t, st, perx, pery, grav, j if (q == 0 and look) else -1, t)
                t_written = min(t_written, written)
                if q == 0 and nx >= 0:
                    # the next event's rows have arrived by now: load what its predictions read
                    prefetch_event_rows(nx, st)

    # the start and the renumbering run once in many collisions: one compiled copy, with the
    # geometry as arguments, serves every variant (each inlined copy of ``predict`` costs a compilation)
    return ((lambda tnow, st: init_events(tnow, st, perx, pery, grav)), run,
            (lambda st: predict_all(0.0, st, perx, pery, grav)))


@nb.njit(cache=True, error_model="numpy")
def min_distance_bruteforce_cells(x, y, Lx, Ly, perx, pery):
    """Smallest centre distance over all pairs, from a fresh unit-cell grid (independent of the lists)."""
    n = x.shape[0]
    ncx = max(int(Lx // 1.0), 1)
    ncy = max(int(Ly // 1.0), 1)
    if perx and ncx < 3:
        ncx = 1
    if pery and ncy < 3:
        ncy = 1
    wx = Lx / ncx
    wy = Ly / ncy
    head = np.full(ncx * ncy, -1, np.int64)
    nxt = np.full(n, -1, np.int64)
    for i in range(n):
        xi = x[i] % Lx if perx else x[i]
        yi = y[i] % Ly if pery else y[i]
        c = cell_index(xi, yi, ncx, ncy, wx, wy)
        nxt[i] = head[c]
        head[c] = i
    best = INF
    for i in range(n):
        xi = x[i] % Lx if perx else x[i]
        yi = y[i] % Ly if pery else y[i]
        c = cell_index(xi, yi, ncx, ncy, wx, wy)
        for o in range(9):
            cc = cell_around(c, o, ncx, ncy, perx, pery)
            j = head[cc] if cc >= 0 else -1
            while j >= 0:
                if j > i:
                    dx = min_image(x[j] - x[i], Lx, perx)
                    dy = min_image(y[j] - y[i], Ly, pery)
                    if perx and ncx == 1:
                        dx -= Lx * np.round(dx / Lx)
                    d = np.sqrt(dx * dx + dy * dy)
                    if d < best:
                        best = d
                j = nxt[j]
    return best
