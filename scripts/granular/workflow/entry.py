"""Run an entry point either under Snakemake ``script:`` or from the command line.

Every ``scripts/*.py`` builds an argparse parser and a function turning the
Snakemake ``snakemake`` object into the same argument list, so both ways of
calling go through one code path (and the command line printed in the log
reproduces the job by hand).
"""
from __future__ import annotations

import contextlib
import os
import shlex
import sys
import time
import traceback


def set_thread_count(threads):
    """Make numba (and BLAS) follow the job's thread count; call before importing numba."""
    n = str(max(1, int(threads)))
    for var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = n


@contextlib.contextmanager
def redirect_to_log(path):
    """Send stdout and stderr to ``path`` (the rule's log), restoring them afterwards."""
    if not path:
        yield
        return
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", buffering=1) as fh:
        old_out, old_err = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = fh
        try:
            yield
        finally:
            sys.stdout, sys.stderr = old_out, old_err


def run(main, script_globals, argv_from_snakemake):
    """Dispatch: ``main(argv)`` with argv from Snakemake's object or from ``sys.argv``.

    ``script_globals`` is the calling script's ``globals()``; Snakemake's ``script:``
    directive injects a global named ``snakemake`` there.
    """
    smk = script_globals.get("snakemake")
    if smk is None:
        return main(sys.argv[1:])
    set_thread_count(getattr(smk, "threads", 1))
    log = smk.log[0] if len(smk.log) else None
    argv = [str(a) for a in argv_from_snakemake(smk)]
    with redirect_to_log(log):
        script = os.path.basename(script_globals.get("__file__", "script"))
        print(f"[{time.strftime('%H:%M:%S')}] equivalent command: python scripts/{script} "
              + " ".join(shlex.quote(a) for a in argv), file=sys.stderr)
        t0 = time.perf_counter()
        try:
            result = main(argv)
        except BaseException:
            traceback.print_exc()  # into the rule's log, where the user looks first
            raise
        print(f"[{time.strftime('%H:%M:%S')}] done in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return result
