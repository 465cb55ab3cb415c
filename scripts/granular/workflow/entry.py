"""Run an entry point either under Snakemake ``script:`` or from the command line.

Every ``scripts/*.py`` builds an argparse parser and a function turning the
Snakemake ``snakemake`` object into the same argument list, so both ways of
calling go through one code path (and the command line printed in the log
reproduces the job by hand).

Every entry point ends with one of the statuses of ``EXIT_STATUSES`` (docs/bad-input.md lists
them with the cases that give each): bad input is 2 everywhere (argparse's own status for an
unknown or malformed option), whatever found it.
"""
from __future__ import annotations

import contextlib
import os
import shlex
import sys
import time
import traceback

#: the exit statuses of every entry point (scripts/*.py), as docs/bad-input.md documents them
EXIT_OK = 0
#: an unexpected error: a Python traceback (a fault of the code, to be reported)
EXIT_FAULT = 1
#: bad input, found before any work: one line ``<script>: error: ...`` naming the option, the
#: parameter, the config entry or the file
EXIT_BAD_INPUT = 2
#: the computation ran but reached no result: the solver did not converge (its file says why),
#: an MD run stopped on inelastic collapse
EXIT_NO_RESULT = 3
#: an output or checkpoint could not be written (disk full, permission lost): nothing partial is
#: left under the final name and the last good checkpoint is kept
EXIT_WRITE_FAILED = 4
EXIT_STATUSES = {
    EXIT_OK: "done",
    EXIT_FAULT: "unexpected error (a traceback: a fault of the code)",
    EXIT_BAD_INPUT: "bad input, found before any work (one line naming it)",
    EXIT_NO_RESULT: "no result: the solver did not converge, or inelastic collapse stopped an MD run",
    EXIT_WRITE_FAILED: "an output could not be written (disk full, permission lost); the last good checkpoint is kept",
}


class BadInput(ValueError):
    """Bad input to an entry point; ``run`` prints it as one line and exits with EXIT_BAD_INPUT."""


class NoResult(RuntimeError):
    """The computation reached no result; ``run`` prints it as one line and exits with EXIT_NO_RESULT."""


def stop(message):
    """Stop on bad input with ``message`` as its one line and EXIT_BAD_INPUT: the Snakefile's answer to a
    bad config before any job (a WorkflowError would add Snakemake's file, line and status 1)."""
    print(message, file=sys.stderr)
    raise SystemExit(EXIT_BAD_INPUT)


def error_line(script, message):
    """The one line an entry point prints for an error: ``<script>: error: <message>``."""
    return f"{script}: error: {message}"


def _call(main, argv, script):
    """``main(argv)``, with BadInput, an input file that cannot be read or lacks what it should hold
    (granular.analysis.runio.RunFileError: the file and the command that remakes it) and a failed
    write (granular.io.OutputWriteError) turned into their one line on stderr and their status."""
    from ..analysis.runio import RunFileError
    from ..io import OutputWriteError

    try:
        return main(argv) or EXIT_OK
    except (BadInput, RunFileError) as e:
        print(error_line(script, e), file=sys.stderr)
        return EXIT_BAD_INPUT
    except NoResult as e:
        print(error_line(script, e), file=sys.stderr)
        return EXIT_NO_RESULT
    except OutputWriteError as e:
        print(error_line(script, e), file=sys.stderr)
        return EXIT_WRITE_FAILED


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


def _script_name(name):
    """The script's own name: Snakemake runs a copy named ``tmpXXXX.<name>.py``."""
    head, sep, rest = name.partition(".")
    return rest if sep and head.startswith("tmp") and rest.endswith(".py") else name


def _checkout_mismatch(smk):
    """The one-line reason this ``script:`` job imported another checkout's granular, or None."""
    from . import checkout

    scriptdir = getattr(smk, "scriptdir", None)
    if not scriptdir or "://" in str(scriptdir):
        return None
    try:
        checkout.check_imported(str(scriptdir))
    except checkout.CheckoutMismatch as e:
        return str(e)
    return None


def run(main, script_globals, argv_from_snakemake):
    """Dispatch: ``main(argv)`` with argv from Snakemake's object or from ``sys.argv``; returns
    the exit status (``sys.exit(run(...))``). Under Snakemake a nonzero status raises SystemExit,
    so the job fails with its one line in the log.

    ``script_globals`` is the calling script's ``globals()``; Snakemake's ``script:``
    directive injects a global named ``snakemake`` there.
    """
    smk = script_globals.get("snakemake")
    script = os.path.basename(script_globals.get("__file__", "script"))
    if smk is None:
        return _call(main, sys.argv[1:], script)
    set_thread_count(getattr(smk, "threads", 1))
    script = _script_name(script)
    log = smk.log[0] if len(smk.log) else None
    argv = [str(a) for a in argv_from_snakemake(smk)]
    with redirect_to_log(log):
        print(f"[{time.strftime('%H:%M:%S')}] equivalent command: python scripts/{script} "
              + " ".join(shlex.quote(a) for a in argv), file=sys.stderr)
        t0 = time.perf_counter()
        mismatch = _checkout_mismatch(smk)
        if mismatch:
            print(error_line(script, mismatch), file=sys.stderr)
            raise SystemExit(EXIT_BAD_INPUT)
        try:
            result = _call(main, argv, script)
        except BaseException:
            traceback.print_exc()  # into the rule's log, where the user looks first
            raise
        print(f"[{time.strftime('%H:%M:%S')}] {'done' if result == EXIT_OK else f'exit status {result}'} in "
              f"{time.perf_counter() - t0:.1f} s", file=sys.stderr)
    if result != EXIT_OK:
        raise SystemExit(result)
    return result
