"""Output files that exist only when complete."""
import os


def write_netcdf_atomic(ds, path):
    """Write an xarray Dataset to ``path`` through a temporary name in the same folder, then rename.

    A reader (or a workflow manager) never sees a half-written file; a failed write leaves
    no temporary file behind.
    """
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    tmp = os.path.join(directory, f".{os.path.basename(path)}.tmp-{os.getpid()}")
    try:
        ds.to_netcdf(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
