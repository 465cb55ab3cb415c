"""Granular hard-disk physics: EDMD engine, scenes, closures, hydrodynamics, analysis."""
from importlib import metadata as _metadata

try:
    __version__ = _metadata.version("granular-leidenfrost")
except _metadata.PackageNotFoundError:  # running from a source tree without install
    __version__ = "0.1.0+src"
