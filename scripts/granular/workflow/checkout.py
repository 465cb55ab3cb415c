"""Every job of the workflow runs the code of the checkout whose Snakefile is running.

Shell rules call ``python scripts/X.py``, so Python puts the checkout's ``scripts/`` first on
the path; Snakemake's ``script:`` directive runs a copy of the script from ``.snakemake/scripts/``
and appends the script's folder *after* site-packages, so there ``import granular`` would find an
installed package first (``pip install -e`` of another clone, or a stale copy). The workflow
therefore puts the checkout's ``scripts/`` first on ``PYTHONPATH`` for every job
(:func:`use_checkout`), checks at start-up which ``granular`` a job's Python imports
(:func:`jobs_import`) and reports an installed package of another checkout in one line
(:func:`installed_elsewhere`). ``entry.run`` repeats the check inside each ``script:`` job
(:func:`check_imported`), where a cluster node's environment may differ.
"""
from __future__ import annotations

import os
import subprocess

_PROBE = "import granular, os; print(os.path.dirname(os.path.abspath(granular.__file__)))"


class CheckoutMismatch(RuntimeError):
    """The jobs would import ``granular`` from somewhere else than the checkout; the message says where."""


def package_dir(scripts):
    """The checkout's package folder, ``scripts/granular``, normalised."""
    return os.path.realpath(os.path.join(scripts, "granular"))


def use_checkout(scripts, environ=None):
    """Put ``scripts`` first on ``PYTHONPATH`` in ``environ`` (default ``os.environ``, which every
    job Snakemake starts inherits); returns the new value."""
    env = os.environ if environ is None else environ
    parts = [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p and os.path.realpath(p) != os.path.realpath(scripts)]
    env["PYTHONPATH"] = os.pathsep.join([scripts] + parts)
    return env["PYTHONPATH"]


def _probe(python, env, cwd):
    """The folder of ``granular`` that ``python`` imports under ``env``, or (None, the error's last line)."""
    try:
        res = subprocess.run([python, "-c", _PROBE], env=env, cwd=cwd, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as e:
        return None, f"{type(e).__name__}: {e}"
    if res.returncode != 0:
        lines = [line for line in res.stderr.strip().splitlines() if line.strip()]
        return None, lines[-1] if lines else f"exit status {res.returncode}"
    return os.path.realpath(res.stdout.strip()), ""


def jobs_import(python, scripts, environ=None):
    """Raise CheckoutMismatch unless ``python``, with the jobs' environment (``environ``, default
    ``os.environ``) and started outside the checkout (as a ``script:`` job is), imports the
    checkout's ``granular``."""
    env = dict(os.environ if environ is None else environ)
    found, error = _probe(python, env, cwd="/")
    want = package_dir(scripts)
    if found == want:
        return
    where = f"imports granular from {found}" if found else f"cannot import granular ({error})"
    raise CheckoutMismatch(f"checkout error: the jobs' Python {python} {where}, not this checkout's {want}; "
                           f"PYTHONPATH is {env.get('PYTHONPATH', '')!r}")


def installed_elsewhere(python, scripts, environ=None):
    """One line naming an installed ``granular`` (found without PYTHONPATH) that is not this
    checkout's, or None: the jobs do not use it (:func:`use_checkout`), but other commands will."""
    env = {k: v for k, v in (os.environ if environ is None else environ).items() if k != "PYTHONPATH"}
    found, _ = _probe(python, env, cwd="/")
    if found is None or found == package_dir(scripts):
        return None
    return (f"checkout note: the installed package granular is {found}, not this checkout's "
            f"{package_dir(scripts)}; the workflow's jobs run this checkout's code (PYTHONPATH), a plain "
            "`python -c 'import granular'` elsewhere runs the installed one")


def check_imported(scriptdir):
    """Inside a job: raise CheckoutMismatch unless the imported ``granular`` is the one under
    ``scriptdir`` (the folder of the job's script in the checkout)."""
    import granular

    found = os.path.realpath(os.path.dirname(os.path.abspath(granular.__file__)))
    want = package_dir(scriptdir)
    if found != want:
        raise CheckoutMismatch(f"checkout error: this job imported granular from {found}, not from its "
                               f"checkout's {want}; put {os.path.dirname(want)} first on PYTHONPATH")
