"""Output files that exist only when complete, and output-path checks.

Every output of the package and of ``scripts/`` is written through :func:`atomic_output`: to a
temporary name beside the target, then renamed (``os.replace`` is atomic on one file system), so
a reader (or a workflow manager) never sees a half-written file and a failed write leaves neither
a partial target nor a temporary file behind. The helpers below are its uses for text, bytes,
netCDF, CSV, figures and numpy archives; add a new kind here rather than another copy.
"""
import os
from contextlib import contextmanager


@contextmanager
def atomic_output(path):
    """Yield a temporary path beside ``path``; on success rename it to ``path``, on failure remove it.

    The folder is created if missing (a workflow manager may remove empty output folders while a
    long run works). The temporary name keeps the target's extension, so writers that infer the
    format from it (matplotlib, ``numpy.savez``) write the right format.
    """
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    base = os.path.basename(path)
    tmp = os.path.join(directory, f".{base}.tmp-{os.getpid()}{os.path.splitext(base)[1]}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_text_atomic(path, text):
    """Write the str ``text`` to ``path`` atomically."""
    with atomic_output(path) as tmp, open(tmp, "w") as fh:
        fh.write(text)


def write_bytes_atomic(path, data):
    """Write the bytes ``data`` to ``path`` atomically."""
    with atomic_output(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)


def write_netcdf_atomic(ds, path):
    """Write an xarray Dataset to ``path`` atomically (:func:`atomic_output`)."""
    with atomic_output(path) as tmp:
        ds.to_netcdf(tmp)


def write_csv_atomic(df, path, float_format="%.6g"):
    """Write a pandas DataFrame to ``path`` as CSV (no index; floats with ``float_format``, None: full
    precision) atomically."""
    with atomic_output(path) as tmp:
        df.to_csv(tmp, index=False, float_format=float_format)


def write_figure_atomic(fig, path, dpi=150):
    """Save a matplotlib figure to ``path`` atomically, the format from the extension."""
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=os.path.splitext(path)[1].lstrip("."))


def write_npz_atomic(path, arrays):
    """Write a dict of arrays as an uncompressed ``.npz`` archive to ``path`` atomically."""
    import numpy as np

    with atomic_output(path) as tmp, open(tmp, "wb") as fh:   # a file object: savez adds no ".npz"
        np.savez(fh, **arrays)


class OutputPathError(ValueError):
    """An output path cannot be written; the message names the option and the path."""


def check_output_path(path, option="--out"):
    """Raise OutputPathError unless a file can be written at ``path`` by ``atomic_output``
    (a temporary name beside it). Nothing is created.

    Catches an empty path, a path naming a folder, a path under a regular file and a folder
    that cannot be written (read-only file system or permissions: a probe file is tried,
    since permission bits do not bind root).
    """
    import tempfile

    if path is None or not str(path).strip():
        raise OutputPathError(f"{option}={path!r}: need a file path")
    path = str(path)
    if path.endswith(os.sep) or os.path.isdir(path):
        raise OutputPathError(f"{option}={path}: is a folder; give a file name inside it")
    if os.path.exists(path) and not os.path.isfile(path):
        raise OutputPathError(f"{option}={path}: exists and is not a regular file")
    folder = os.path.dirname(os.path.abspath(path))
    existing = folder
    while not os.path.exists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise OutputPathError(f"{option}={path}: {existing} is a regular file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".write-test-")
        os.close(fd)
        os.remove(probe)
    except OSError as e:
        raise OutputPathError(f"{option}={path}: cannot write in the folder {existing} ({e.strerror})") from None
