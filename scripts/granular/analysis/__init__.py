"""Analysis of MD runs: collection into datasets, kappa wall fits, closure fits,
replica combination, per-scene tables and error-against-run-time studies.

Modules (one job each):
- ``runio``: read one run netCDF (attributes, scalars, profiles) and CPU-time bookkeeping.
- ``collect``: gather a scene's runs into one xarray dataset with coords (nu, g, seed).
- ``wallfit``: weighted linear fit of T^1.5 near each wall and kappa from the wall flux.
- ``kappa_fit``: Eq. (5) with its dense-branch coefficients free, and the fixed form.
- ``replicas``: combine seeds of one sweep point.
- ``tables``: per-scene tables (value, error, closure, deviation, collisions, CPU s).
- ``error_time``: standard error against CPU time from block averages of growing prefixes.
- ``entry``: glue that lets every ``scripts/*.py`` run under Snakemake ``script:`` and argparse.
"""
