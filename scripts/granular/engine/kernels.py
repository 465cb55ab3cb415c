"""Event-driven dynamics of hard disks (d = m = 1) in numba.

Algorithm (one event per particle, a tournament tree over particles, lazy
invalidation by trajectory counters):

* every particle keeps its own clock ``tl`` and its state (x, y, vx, vy) at that
  clock; it is advanced only when it takes part in an event;
* every particle holds one predicted event (pair collision, cell crossing or
  wall) and the trajectory counter of its partner at prediction time; an event
  whose partner's counter has moved on is stale and the particle is simply
  re-predicted when it pops (Lubachevsky's scheme);
* when a particle is re-predicted, each neighbour whose own event is later than
  the new pair time takes that pair event too, which keeps the invariant that a
  particle's stored time never exceeds its true next event;
* the minimum over particles is kept in a complete binary tournament tree.

Stability follows Bannerman, Strobl, Formella and Poeschel (2014): a pair that
overlaps by round-off and approaches collides now, a pair that overlaps and
recedes is left alone; the collision normal is normalised by the actual
distance, so round-off cannot let disks pass through each other or a wall.

Which boundaries, whether there is gravity, whether walls are thermal and
whether the TC model is on are compile-time constants of ``make_kernels``: a
scene compiles only what it uses (LLVM removes the dead branches), and the
numba cache keeps one compiled copy per combination.

Walls: index 0 = x low, 1 = x high, 2 = y low, 3 = y high. A disk touches the
wall at x = 0 when its centre is at x = 1/2. Gravity, when on, is -g along y.
"""
import numba as nb
import numpy as np

from .rng import normal, uniform_open0

INF = np.inf

# event kinds
EV_PAIR = 0
EV_CELL = 1
EV_WALL = 2

# indices into the float parameter array ``prm``
P_LX, P_LY, P_WX, P_WY, P_G, P_R, P_TC = 0, 1, 2, 3, 4, 5, 6
P_TW = 7  # wall temperatures at 7..10
N_PRM = 11

# indices into the accumulator array ``acc``
A_DISSIPATED = 0  # energy lost in pair collisions
A_IMPULSE = 1  # 1..4 momentum given to each wall (magnitude)
A_WALL_ENERGY = 5  # 5..8 energy given to the gas by each wall
N_ACC = 9

# indices into the counter array ``ctr``
C_PAIR, C_EVENTS, C_STALE, C_CELL, C_WALL, C_TC_ELASTIC, C_ERROR = 0, 1, 2, 3, 4, 5, 6
N_CTR = 8

# status codes of ``run``
ST_TIME, ST_COLLISIONS = 0, 1
ERR_NAN, ERR_BACKWARDS, ERR_CELL_FULL = -1, -2, -3

WALL_ELASTIC, WALL_THERMAL, WALL_NONE = 0, 1, 2


@nb.njit(cache=True, inline="always", error_model="numpy")
def pair_time(dx, dy, dvx, dvy):
    """Time to contact of two unit disks; inf if they never touch. Stable form."""
    b = dx * dvx + dy * dvy
    if b >= 0.0:
        return INF
    arg = dx * dx + dy * dy - 1.0
    if arg <= 0.0:
        return 0.0
    v2 = dvx * dvx + dvy * dvy
    disc = b * b - v2 * arg
    if disc <= 0.0:
        return INF
    return arg / (-b + np.sqrt(disc))


@nb.njit(cache=True, inline="always", error_model="numpy")
def linear_exit(pos, vel, lo, hi):
    """Time and side (0 low, 1 high) at which linear motion leaves [lo, hi]."""
    if vel > 0.0:
        return max((hi - pos) / vel, 0.0), 1
    if vel < 0.0:
        return max((lo - pos) / vel, 0.0), 0
    return INF, -1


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


@nb.njit(cache=True, inline="always", error_model="numpy")
def tree_update(tree, P, ev_t, p):
    # climb from the leaf; stop as soon as a node keeps a winner other than p,
    # since nothing above it can change then
    node = (P + p) >> 1
    while node > 0:
        a = tree[2 * node]
        b = tree[2 * node + 1]
        w = a if ev_t[a] <= ev_t[b] else b
        if w == tree[node] and w != p:
            break
        tree[node] = w
        node >>= 1


@nb.njit(cache=True, inline="always", error_model="numpy")
def advance(i, t, x, y, vx, vy, tl, g, grav):
    dt = t - tl[i]
    x[i] += vx[i] * dt
    if grav:
        y[i] += (vy[i] - 0.5 * g * dt) * dt
        vy[i] -= g * dt
    else:
        y[i] += vy[i] * dt
    tl[i] = t


@nb.njit(cache=True, inline="always", error_model="numpy")
def predict(i, tnow, x, y, vx, vy, tl, ev_t, ev_p, ev_kind, ev_dir, ev_pc, cnt,
            tree, P, cell_of, cell_n, cell_list, ncx, ncy, prm,
            perx, pery, grav):
    """Predict particle i's next event (i is at time tnow) and offer pair events to its neighbours."""
    Lx = prm[P_LX]
    Ly = prm[P_LY]
    wx = prm[P_WX]
    wy = prm[P_WY]
    g = prm[P_G]
    xi = x[i]
    yi = y[i]
    vxi = vx[i]
    vyi = vy[i]
    c = cell_of[i]
    cx = c % ncx
    cy = c // ncx

    best = INF
    bkind = EV_CELL
    bdir = -1
    bp = -1

    # cell crossings along x (no gravity along x)
    tcx, side = linear_exit(xi, vxi, cx * wx, (cx + 1) * wx)
    if side >= 0 and (perx or (side == 0 and cx > 0) or (side == 1 and cx < ncx - 1)):
        if tcx < best:
            best = tcx
            bdir = side
    # cell crossings along y
    if grav:
        ylo = cy * wy
        t_up = INF
        if pery or cy < ncy - 1:
            t_up = rise_time(ylo + wy - yi, vyi, g)
        if t_up < INF:
            if t_up < best:
                best = t_up
                bdir = 3
        elif pery or cy > 0:
            t_dn = fall_time(yi - ylo, vyi, g)
            if t_dn < best:
                best = t_dn
                bdir = 2
    else:
        tcy, side = linear_exit(yi, vyi, cy * wy, (cy + 1) * wy)
        if side >= 0 and (pery or (side == 0 and cy > 0) or (side == 1 and cy < ncy - 1)):
            if tcy < best:
                best = tcy
                bdir = 2 + side

    # walls
    if not perx:
        tw, side = linear_exit(xi, vxi, 0.5, Lx - 0.5)
        if side >= 0 and tw <= best:
            best = tw
            bkind = EV_WALL
            bdir = side
    if not pery:
        if grav:
            tw = fall_time(yi - 0.5, vyi, g)
            if tw <= best:
                best = tw
                bkind = EV_WALL
                bdir = 2
            tw = rise_time(Ly - 0.5 - yi, vyi, g)
            if tw <= best:
                best = tw
                bkind = EV_WALL
                bdir = 3
        else:
            tw, side = linear_exit(yi, vyi, 0.5, Ly - 0.5)
            if side >= 0 and tw <= best:
                best = tw
                bkind = EV_WALL
                bdir = 2 + side

    # neighbours in the 3x3 block of cells
    for oy in range(-1, 2):
        ky = cy + oy
        sy = 0.0
        if ky < 0:
            if not pery:
                continue
            ky += ncy
            sy = -Ly
        elif ky >= ncy:
            if not pery:
                continue
            ky -= ncy
            sy = Ly
        for ox in range(-1, 2):
            kx = cx + ox
            sx = 0.0
            if kx < 0:
                if not perx:
                    continue
                kx += ncx
                sx = -Lx
            elif kx >= ncx:
                if not perx:
                    continue
                kx -= ncx
                sx = Lx
            cc = ky * ncx + kx
            for s in range(cell_n[cc]):
                j = cell_list[cc, s]
                if j == i:
                    continue
                dtj = tnow - tl[j]
                if grav:
                    vyj = vy[j] - g * dtj
                    yj = y[j] + (vy[j] - 0.5 * g * dtj) * dtj
                else:
                    vyj = vy[j]
                    yj = y[j] + vyj * dtj
                xj = x[j] + vx[j] * dtj
                dt = pair_time(xj + sx - xi, yj + sy - yi, vx[j] - vxi, vyj - vyi)
                if dt < INF:
                    if dt < best:
                        best = dt
                        bkind = EV_PAIR
                        bp = j
                    tc = tnow + dt
                    if tc < ev_t[j]:
                        ev_t[j] = tc
                        ev_kind[j] = EV_PAIR
                        ev_p[j] = i
                        ev_pc[j] = cnt[i]
                        tree_update(tree, P, ev_t, j)

    ev_t[i] = tnow + best
    if bkind == EV_PAIR:
        ev_p[i] = bp
        ev_pc[i] = cnt[bp]
    else:
        ev_p[i] = -1
    ev_kind[i] = bkind
    ev_dir[i] = bdir
    tree_update(tree, P, ev_t, i)


@nb.njit(cache=True, error_model="numpy")
def build_cells(x, y, cell_of, slot, cell_n, cell_list, ncx, ncy, wx, wy):
    """Assign every particle to its cell; returns False if a cell overflows."""
    cell_n[:] = 0
    cap = cell_list.shape[1]
    for i in range(x.shape[0]):
        cx = min(max(int(x[i] / wx), 0), ncx - 1)
        cy = min(max(int(y[i] / wy), 0), ncy - 1)
        c = cy * ncx + cx
        if cell_n[c] >= cap:
            return False
        cell_list[c, cell_n[c]] = i
        slot[i] = cell_n[c]
        cell_n[c] += 1
        cell_of[i] = c
    return True


@nb.njit(cache=True, error_model="numpy")
def sync_all(t, x, y, vx, vy, tl, g, grav):
    """Advance every particle's own clock to t (trajectories unchanged)."""
    for i in range(x.shape[0]):
        advance(i, t, x, y, vx, vy, tl, g, grav)


@nb.njit(cache=True, error_model="numpy")
def rebase(t, tl, ev_t, tlast):
    """Shift the time origin to t, keeping relative times (bounded round-off in long runs)."""
    n = tl.shape[0]
    for i in range(n):
        tl[i] -= t
        ev_t[i] -= t
        tlast[i] -= t


def make_kernels(perx, pery, grav, wall_kinds, resample_tangential, tc_on):
    """Compile (or load from cache) the kernels for one boundary/gravity combination.

    ``wall_kinds`` is a 4-tuple of WALL_* codes for x low, x high, y low, y high
    (WALL_NONE in a periodic direction). Returns (init_events, run).
    """
    perx = bool(perx)
    pery = bool(pery)
    grav = bool(grav)
    wk0, wk1, wk2, wk3 = (int(w) for w in wall_kinds)
    rtang = bool(resample_tangential)
    tcon = bool(tc_on)

    @nb.njit(cache=True, error_model="numpy")
    def init_events(tnow, x, y, vx, vy, tl, ev_t, ev_p, ev_kind, ev_dir, ev_pc, cnt,
                    tree, P, cell_of, cell_n, cell_list, ncx, ncy, prm):
        n = x.shape[0]
        for i in range(n):
            ev_t[i] = INF
        ev_t[n] = INF
        for k in range(P):
            tree[P + k] = k if k < n else n
        for node in range(P - 1, 0, -1):
            a = tree[2 * node]
            b = tree[2 * node + 1]
            tree[node] = a if ev_t[a] <= ev_t[b] else b
        for i in range(n):
            predict(i, tnow, x, y, vx, vy, tl, ev_t, ev_p, ev_kind, ev_dir, ev_pc, cnt,
                    tree, P, cell_of, cell_n, cell_list, ncx, ncy, prm,
                    perx, pery, grav)

    @nb.njit(cache=True, error_model="numpy")
    def run(t_stop, max_pair, x, y, vx, vy, tl, ev_t, ev_p, ev_kind, ev_dir, ev_pc, cnt, tlast,
            tree, P, cell_of, slot, cell_n, cell_list, ncx, ncy, prm, acc, ctr, rng):
        """Process events up to time t_stop or until ctr[C_PAIR] reaches max_pair.

        Particles are left at their own clocks. Returns a status code.
        """
        Lx = prm[P_LX]
        Ly = prm[P_LY]
        g = prm[P_G]
        rest = prm[P_R]
        tc = prm[P_TC]
        cap = cell_list.shape[1]
        tprev = -INF
        while True:
            i = tree[1]
            t = ev_t[i]
            if t > t_stop:
                return ST_TIME
            if ctr[C_PAIR] >= max_pair:
                return ST_COLLISIONS
            if not (t == t):
                ctr[C_ERROR] = ERR_NAN
                return ERR_NAN
            if t < tprev:
                ctr[C_ERROR] = ERR_BACKWARDS
                return ERR_BACKWARDS
            tprev = t
            ctr[C_EVENTS] += 1
            kind = ev_kind[i]
            if kind == EV_PAIR:
                j = ev_p[i]
                advance(i, t, x, y, vx, vy, tl, g, grav)
                if cnt[j] != ev_pc[i]:
                    ctr[C_STALE] += 1
                    predict(i, t, x, y, vx, vy, tl, ev_t, ev_p, ev_kind, ev_dir, ev_pc, cnt,
                            tree, P, cell_of, cell_n, cell_list, ncx, ncy, prm,
                            perx, pery, grav)
                    continue
                advance(j, t, x, y, vx, vy, tl, g, grav)
                dx = x[j] - x[i]
                dy = y[j] - y[i]
                if perx:
                    if dx > 0.5 * Lx:
                        dx -= Lx
                    elif dx < -0.5 * Lx:
                        dx += Lx
                if pery:
                    if dy > 0.5 * Ly:
                        dy -= Ly
                    elif dy < -0.5 * Ly:
                        dy += Ly
                inv = 1.0 / np.sqrt(dx * dx + dy * dy)
                nx = dx * inv
                ny = dy * inv
                vn = (vx[j] - vx[i]) * nx + (vy[j] - vy[i]) * ny
                if vn < 0.0:
                    rr = rest
                    if tcon:
                        if t - tlast[i] < tc or t - tlast[j] < tc:
                            rr = 1.0
                            ctr[C_TC_ELASTIC] += 1
                    a = 0.5 * (1.0 + rr) * vn
                    vx[i] += a * nx
                    vy[i] += a * ny
                    vx[j] -= a * nx
                    vy[j] -= a * ny
                    acc[A_DISSIPATED] += 0.25 * (1.0 - rr * rr) * vn * vn
                    tlast[i] = t
                    tlast[j] = t
                    ctr[C_PAIR] += 1
                cnt[i] += 1
                cnt[j] += 1
                predict(i, t, x, y, vx, vy, tl, ev_t, ev_p, ev_kind, ev_dir, ev_pc, cnt,
                        tree, P, cell_of, cell_n, cell_list, ncx, ncy, prm,
                        perx, pery, grav)
                predict(j, t, x, y, vx, vy, tl, ev_t, ev_p, ev_kind, ev_dir, ev_pc, cnt,
                        tree, P, cell_of, cell_n, cell_list, ncx, ncy, prm,
                        perx, pery, grav)
            elif kind == EV_CELL:
                advance(i, t, x, y, vx, vy, tl, g, grav)
                ctr[C_CELL] += 1
                c = cell_of[i]
                cx = c % ncx
                cy = c // ncx
                d = ev_dir[i]
                if d == 0:
                    cx -= 1
                    if cx < 0:
                        cx += ncx
                        x[i] += Lx
                elif d == 1:
                    cx += 1
                    if cx >= ncx:
                        cx -= ncx
                        x[i] -= Lx
                elif d == 2:
                    cy -= 1
                    if cy < 0:
                        cy += ncy
                        y[i] += Ly
                else:
                    cy += 1
                    if cy >= ncy:
                        cy -= ncy
                        y[i] -= Ly
                nc = cy * ncx + cx
                # swap-remove from the old cell, append to the new one
                s = slot[i]
                last = cell_list[c, cell_n[c] - 1]
                cell_list[c, s] = last
                slot[last] = s
                cell_n[c] -= 1
                if cell_n[nc] >= cap:
                    ctr[C_ERROR] = ERR_CELL_FULL
                    return ERR_CELL_FULL
                cell_list[nc, cell_n[nc]] = i
                slot[i] = cell_n[nc]
                cell_n[nc] += 1
                cell_of[i] = nc
                predict(i, t, x, y, vx, vy, tl, ev_t, ev_p, ev_kind, ev_dir, ev_pc, cnt,
                        tree, P, cell_of, cell_n, cell_list, ncx, ncy, prm,
                        perx, pery, grav)
            else:
                advance(i, t, x, y, vx, vy, tl, g, grav)
                ctr[C_WALL] += 1
                w = ev_dir[i]
                if w == 0:
                    wk = wk0
                elif w == 1:
                    wk = wk1
                elif w == 2:
                    wk = wk2
                else:
                    wk = wk3
                # normal points into the gas; v_n < 0 means moving into the wall
                sign = 1.0 if (w == 0 or w == 2) else -1.0
                if w < 2:
                    vn = sign * vx[i]
                    vt = vy[i]
                else:
                    vn = sign * vy[i]
                    vt = vx[i]
                e_before = 0.5 * (vn * vn + vt * vt)
                if wk == WALL_THERMAL:
                    tw = prm[P_TW + w]
                    vn_new = np.sqrt(-2.0 * tw * np.log(uniform_open0(rng)))
                    if rtang:
                        vt = np.sqrt(tw) * normal(rng)
                else:
                    vn_new = -vn
                if vn_new < 0.0:
                    vn_new = -vn_new
                acc[A_IMPULSE + w] += vn_new - vn
                acc[A_WALL_ENERGY + w] += 0.5 * (vn_new * vn_new + vt * vt) - e_before
                if w < 2:
                    vx[i] = sign * vn_new
                    vy[i] = vt
                else:
                    vy[i] = sign * vn_new
                    vx[i] = vt
                cnt[i] += 1
                predict(i, t, x, y, vx, vy, tl, ev_t, ev_p, ev_kind, ev_dir, ev_pc, cnt,
                        tree, P, cell_of, cell_n, cell_list, ncx, ncy, prm,
                        perx, pery, grav)

    return init_events, run
