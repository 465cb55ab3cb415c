"""The size of the processor's last-level data cache, which decides whether the event loop looks one
event ahead (``kernels.P_LOOKAHEAD``, set by ``HardDiskSystem``).

Read from Linux's description of the first processor's caches (``/sys/devices/system/cpu/cpu0/cache``:
the largest level that holds data); where that is missing (another system, a restricted container)
``FALLBACK_BYTES``. The value only moves a speed threshold: trajectories do not depend on it.
"""
import functools
import os

CACHE_DIR = "/sys/devices/system/cpu/cpu0/cache"
#: the last-level cache assumed where the system does not say (a laptop has 8-32 MB)
FALLBACK_BYTES = 16 << 20


def _size_bytes(text):
    """'32768K' -> 33554432; '1M' -> 1048576; a plain number is bytes."""
    text = text.strip().upper()
    scale = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}.get(text[-1:], 1)
    return int(text.rstrip("KMG")) * scale


@functools.lru_cache(maxsize=None)
def last_level_cache_bytes(cache_dir=CACHE_DIR):
    """Bytes of the highest cache level that holds data (shared or not), or ``FALLBACK_BYTES``
    (read once per folder: every renumbering of a system asks again)."""
    best_level, best_size = -1, None
    try:
        entries = sorted(os.listdir(cache_dir))
    except OSError:
        return FALLBACK_BYTES
    for name in entries:
        if not name.startswith("index"):
            continue
        path = os.path.join(cache_dir, name)
        try:
            with open(os.path.join(path, "type")) as f:
                kind = f.read().strip()
            with open(os.path.join(path, "level")) as f:
                level = int(f.read())
            with open(os.path.join(path, "size")) as f:
                size = _size_bytes(f.read())
        except (OSError, ValueError):
            continue
        if kind in ("Data", "Unified") and level > best_level and size > 0:
            best_level, best_size = level, size
    return best_size if best_size is not None else FALLBACK_BYTES
