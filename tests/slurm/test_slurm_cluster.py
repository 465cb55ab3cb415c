"""The real SLURM test (tests/slurm/run_slurm_test.sh), run from pytest on request.

Skipped unless RUN_SLURM_TEST=1: it needs root, Debian's slurm-wlm and munge
(installed by tools/slurm/up.sh when missing), starts daemons, and takes
minutes. The default test suite never depends on SLURM.

    RUN_SLURM_TEST=1 python -m pytest -q tests/slurm
"""
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "tests" / "slurm" / "run_slurm_test.sh"

pytestmark = pytest.mark.skipif(
    os.environ.get("RUN_SLURM_TEST") != "1",
    reason="real SLURM test: set RUN_SLURM_TEST=1 (root, Debian; brings up a single-node cluster)",
)


def test_tiny_config_through_slurm_matches_local_run():
    if os.geteuid() != 0:
        pytest.skip("needs root to start munged, slurmctld and slurmd")
    if shutil.which("apt-get") is None and shutil.which("slurmctld") is None:
        pytest.skip("needs Debian's slurm-wlm (or apt-get to install it)")
    proc = subprocess.run(["bash", str(SCRIPT)], cwd=REPO, capture_output=True, text=True, timeout=3600)
    tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-60:])
    assert proc.returncode == 0, f"run_slurm_test.sh exited {proc.returncode}:\n{tail}"
    assert "[slurm-test] PASS" in proc.stderr, tail
