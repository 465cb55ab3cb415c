"""The memory a run needs, estimated from its size before anything is allocated.

A run too big for the machine should be refused with a message naming N and
the estimate, not die half-way with a MemoryError. The engine's arrays are
counted from the table of the state's arrays (``kernels.STATE_ARRAYS``: per
particle and per cell of list centres over the box's area) and the 8-ary event
tree of about 8N/7 times; a
checkpoint copies them once more (``state_dict``), and building the initial
state (lattice, velocities, spatial order, the overlap check's grid) needs a
few more arrays of N. The measurement keeps one row per sample.
"""
import os

import numpy as np

from .kernels import STATE_ARRAYS, tree_layout
from .system import SHELL_HALF_WIDTH, list_radius


def _bytes_per(*lengths):
    """Bytes per entry of the state's arrays whose length is one of ``lengths`` (kernels.STATE_ARRAYS)."""
    return sum(int(np.prod(entry)) * np.dtype(dtype).itemsize
               for _, length, entry, dtype in STATE_ARRAYS if length in lengths)


#: the state's arrays per disk (kinematics and event rows, neighbour list, cell and slot), the TC
#: clocks and flight starts counted too (they exist only with the TC model or moments: an upper bound)
BYTES_PER_PARTICLE = _bytes_per("disk", "tc", "moments")
#: the state's arrays per cell of list centres (count, members, the bound of their shells)
BYTES_PER_CELL = _bytes_per("cell")
#: arrays of N alive while the initial state is built (lattice, velocities, Morton keys, argsort, copies)
BUILD_BYTES_PER_PARTICLE = 200
#: the overlap check's grid of unit cells (int64 head per cell)
BUILD_BYTES_PER_AREA = 8


def engine_bytes(N, area):
    """Bytes of a ``HardDiskSystem`` of N disks in a box of ``area`` d^2 (default list shell):
    dict with ``disks`` (per-disk arrays and the event tree) and ``box`` (the cells)."""
    N = int(N)
    tree_size = tree_layout(N)[1]
    rnl = list_radius(SHELL_HALF_WIDTH)
    cells = area / (rnl * rnl) + 3.0
    return {"disks": float(N * BYTES_PER_PARTICLE + 8 * tree_size), "box": cells * BYTES_PER_CELL}


def run_bytes(N, area, n_samples=0, bytes_per_sample=0):
    """Peak bytes of a run: the engine twice (the checkpoint's copy), building the initial state,
    and ``n_samples + 1`` rows of ``bytes_per_sample`` measurement arrays. Dict with ``disks``,
    ``box`` (area-proportional: cells and grids) and ``samples``; their sum is the estimate."""
    eng = engine_bytes(N, area)
    return {"disks": 2.0 * eng["disks"] + N * BUILD_BYTES_PER_PARTICLE,
            "box": 2.0 * eng["box"] + area * BUILD_BYTES_PER_AREA,
            "samples": (n_samples + 1.0) * bytes_per_sample}


def available_bytes():
    """Memory this process may still use (MemAvailable, capped by a cgroup limit), or None if unknown."""
    avail = None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = float(line.split()[1]) * 1024.0
                    break
    except OSError:
        pass
    for limit_file, usage_file in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                                   ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                                    "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            with open(limit_file) as fh:
                raw = fh.read().strip()
            with open(usage_file) as fh:
                used = float(fh.read().strip())
        except (OSError, ValueError):
            continue
        if raw.isdigit() and float(raw) < 1e18:  # "max" or a huge number: no limit
            room = float(raw) - used
            avail = room if avail is None else min(avail, room)
        break
    if avail is None:
        try:
            avail = float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            return None
    return max(avail, 0.0)


def human(nbytes):
    """'3.2 GB' style size."""
    for unit, scale in (("PB", 1e15), ("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{int(nbytes)} B"

