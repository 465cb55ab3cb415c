"""Output files that exist only when complete, and output-path checks.

Every output of the package and of ``scripts/`` is written through :func:`atomic_output`: to a
temporary name beside the target, then renamed (``os.replace`` is atomic on one file system), so
a reader (or a workflow manager) never sees a half-written file and a failed write leaves neither
a partial target nor a temporary file behind. The helpers below are its uses for text, bytes,
netCDF, CSV, figures and numpy archives; add a new kind here rather than another copy.

A write that fails on the file system (disk full, quota, permission lost, a read-only remount)
raises :class:`OutputWriteError` with one line naming the file and the cause; the file under the
final name, if one was there (the last good checkpoint), is left as it was.
"""
import errno
import os
from contextlib import contextmanager

#: below this many free bytes at the moment a write fails, the failure is the disk being full
#: (netCDF reports ENOSPC only as "NetCDF: HDF error")
FULL_BELOW_BYTES = 1 << 20


class OutputWriteError(OSError):
    """An output could not be written; the message names the file and the cause in one line
    (``errno`` keeps the system's code, None where the writer gave none)."""

    def __init__(self, code, message):
        super().__init__(code, message)
        self.message = message

    def __str__(self):
        return self.message


def _free_bytes(directory):
    try:
        st = os.statvfs(directory)
    except OSError:
        return None
    return st.f_bavail * st.f_frsize


def _write_failure(path, directory, exc):
    """The one-line cause of a failed write of ``path``: disk full, permission, or the error itself."""
    code = getattr(exc, "errno", None)
    free = _free_bytes(directory)
    if code in (errno.ENOSPC, errno.EDQUOT) or (free is not None and free < FULL_BELOW_BYTES):
        cause = (f"the disk is full ({free / 1e3:.0f} kB free in {directory})" if free is not None
                 else f"the disk is full ({os.strerror(code)})")
    elif code in (errno.EACCES, errno.EPERM, errno.EROFS):
        cause = f"no permission to write in {directory} ({os.strerror(code)})"
    else:
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        cause = f"{type(exc).__name__}: {text[:160]}"
    return OutputWriteError(code, f"cannot write {path}: {cause}; nothing was written under that name")


def _is_write_failure(exc):
    """OSError, or the RuntimeError the netCDF library raises for a failed write ("NetCDF: HDF error")."""
    return isinstance(exc, OSError) or (isinstance(exc, RuntimeError) and "NetCDF" in str(exc))


@contextmanager
def atomic_output(path):
    """Yield a temporary path beside ``path``; on success rename it to ``path``, on failure remove it.

    The folder is created if missing (a workflow manager may remove empty output folders while a
    long run works). The temporary name keeps the target's extension, so writers that infer the
    format from it (matplotlib, ``numpy.savez``) write the right format. A failure of the file
    system (see ``_is_write_failure``) is raised as OutputWriteError naming ``path`` and the cause
    (disk full, permission); a file already under ``path`` is never touched by a failed write.
    """
    directory = os.path.dirname(os.path.abspath(path))
    base = os.path.basename(path)
    tmp = os.path.join(directory, f".{base}.tmp-{os.getpid()}{os.path.splitext(base)[1]}")
    try:
        os.makedirs(directory, exist_ok=True)
        yield tmp
        os.replace(tmp, path)
    except Exception as exc:  # noqa: BLE001 - only file-system failures are translated, the rest re-raised
        if isinstance(exc, OutputWriteError) or not _is_write_failure(exc):
            raise
        raise _write_failure(path, directory, exc) from None  # the cause before the partial file goes
    finally:
        try:
            if os.path.exists(tmp):
                os.remove(tmp)
        except OSError:
            pass  # a folder that lost its permission: nothing more can be done here


def write_text_atomic(path, text):
    """Write the str ``text`` to ``path`` atomically."""
    with atomic_output(path) as tmp, open(tmp, "w") as fh:
        fh.write(text)


def write_netcdf_atomic(ds, path):
    """Write an xarray Dataset to ``path`` atomically (:func:`atomic_output`)."""
    with atomic_output(path) as tmp:
        ds.to_netcdf(tmp)


def write_csv_atomic(df, path, float_format="%.6g"):
    """Write a pandas DataFrame to ``path`` as CSV (no index; floats with ``float_format``, None: full
    precision) atomically."""
    with atomic_output(path) as tmp:
        df.to_csv(tmp, index=False, float_format=float_format)


def write_figure_atomic(fig, path, dpi):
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
    if path is None or not str(path).strip():
        raise OutputPathError(f"{option}={path!r}: need a file path")
    path = str(path)
    if path.endswith(os.sep) or os.path.isdir(path):
        raise OutputPathError(f"{option}={path}: is a folder; give a file name inside it")
    if os.path.exists(path) and not os.path.isfile(path):
        raise OutputPathError(f"{option}={path}: exists and is not a regular file")
    check_output_folder(os.path.dirname(os.path.abspath(path)), f"{option}={path}")


def check_output_folder(folder, label):
    """Raise OutputPathError (starting with ``label``) unless files can be written under the folder
    ``folder``, which may not exist yet: its nearest existing ancestor must be a folder that takes a
    file (a probe file is written and removed). Nothing is created."""
    import tempfile

    existing = os.path.abspath(folder)
    while not os.path.exists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise OutputPathError(f"{label}: {existing} is a regular file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".write-test-")
        os.close(fd)
        os.remove(probe)
    except OSError as e:
        raise OutputPathError(f"{label}: cannot write in the folder {existing} ({e.strerror})") from None


class InputFileError(ValueError):
    """An input file is missing, empty, a folder, not netCDF, or truncated; the message names it."""


def open_netcdf(path, label, expected):
    """Open the netCDF file ``path`` fully loaded (closed on return) as an xarray Dataset.

    InputFileError ``"<label> '<path>' <what is wrong> (<expected>)"`` for a missing, empty, folder
    or unreadable (no netCDF/HDF5 signature, truncated, damaged) file: one line, never a backend's
    traceback. ``label`` names the kind of file ("MD run file"), ``expected`` what it should be.
    """
    import xarray as xr

    path = str(path)
    if not os.path.exists(path):
        raise InputFileError(f"{label} {path!r} does not exist ({expected})")
    if os.path.isdir(path):
        raise InputFileError(f"{label} {path!r} is a folder ({expected})")
    if os.path.getsize(path) == 0:
        raise InputFileError(f"{label} {path!r} is empty ({expected})")
    with open(path, "rb") as fh:
        head = fh.read(8)
    if not (head[:3] == b"CDF" or head == b"\x89HDF\r\n\x1a\n"):
        raise InputFileError(f"{label} {path!r} is not a netCDF file (no netCDF or HDF5 signature; {expected})")
    try:
        with xr.open_dataset(path) as ds:
            return ds.load()
    except Exception as exc:  # noqa: BLE001 - xarray's backends raise ValueError, OSError, RuntimeError, ...
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputFileError(f"{label} {path!r} is truncated or damaged ({first[:120]}; {expected})") from None
