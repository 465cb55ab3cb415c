"""Event-driven molecular dynamics of inelastic hard disks."""
from .system import Boundaries, HardDiskSystem, SimulationError, min_pair_distance  # noqa: F401
