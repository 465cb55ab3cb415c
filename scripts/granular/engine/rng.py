"""xoshiro256** random numbers inside numba kernels.

The generator state is a uint64[4] array owned by the simulation state, so a
checkpoint can store it and a resumed run draws exactly the same numbers as an
uninterrupted one (numba's built-in np.random state cannot be saved).
"""
import numba as nb
import numpy as np

_U11 = np.uint64(11)
_SCALE = 1.0 / 9007199254740992.0  # 2**-53


def seed_state(seed):
    """Return a fresh uint64[4] xoshiro state derived from an integer seed."""
    state = np.random.SeedSequence(int(seed)).generate_state(4, dtype=np.uint64)
    if not state.any():  # the all-zero state is the generator's only fixed point
        state[0] = np.uint64(1)
    return state


@nb.njit(cache=True, inline="always", error_model="numpy")
def _rotl(x, k):
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@nb.njit(cache=True, inline="always", error_model="numpy")
def next_u64(s):
    result = _rotl(s[1] * np.uint64(5), 7) * np.uint64(9)
    t = s[1] << np.uint64(17)
    s[2] ^= s[0]
    s[3] ^= s[1]
    s[1] ^= s[2]
    s[0] ^= s[3]
    s[2] ^= t
    s[3] = _rotl(s[3], 45)
    return result


@nb.njit(cache=True, inline="always", error_model="numpy")
def uniform_open0(s):
    """Uniform on (0, 1]: safe as the argument of a logarithm."""
    return ((next_u64(s) >> _U11) + np.uint64(1)) * _SCALE


@nb.njit(cache=True, inline="always", error_model="numpy")
def normal(s):
    """Standard normal by Box-Muller (one of the pair; simplicity over speed, walls are rare events)."""
    u1 = uniform_open0(s)
    u2 = uniform_open0(s)
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


@nb.njit(cache=True, error_model="numpy")
def draw_uniform(s, n):
    out = np.empty(n)
    for k in range(n):
        out[k] = uniform_open0(s)
    return out
