"""Analysis of MD runs: collection into datasets, the estimators, closure fits, replica
combination, the validation checks, per-scene tables and error-against-run-time studies.

Modules (one job each):
- ``runio``: read one run netCDF (attributes, scalars, profiles) and CPU-time bookkeeping.
- ``collect``: gather a scene's runs into one xarray dataset with coords (nu, g, seed).
- ``linefit``: the least-squares straight line (with and without errors).
- ``wallfit``: the thermal-wall kappa estimator (``wall_kappa``): T^1.5 slope near each wall,
  the wall's flux carried to the window, jackknife errors.
- ``helfand``: equilibrium kappa from the energy's Einstein-Helfand moment.
- ``kappa_fit``: Eq. (5) with its dense-branch coefficients free, and the fixed form.
- ``replicas``: combine seeds of one sweep point; their scatter against the claimed errors.
- ``leidenfrost``: (R, F, f) of a Leidenfrost run and the box of a case at any N.
- ``leidenfrost_sweep``: MD against hydrodynamics along a sweep of F or R.
- ``oscillation``: the levitating cluster's centre-of-mass spectrum and its effect on profiles.
- ``validation``: the validation report's checks, one function per check.
- ``tables``: per-scene tables (value, error, closure, deviation, collisions, CPU s).
- ``error_time``: standard error against CPU time from block averages of growing prefixes.
- ``sweep``: the workflow configuration expanded into runs (file names, options, cost).
- ``configs``: configurations that extend another one (``extends:``).
- ``config_check``: physical checks of a configuration after its schema.
- ``entry``: glue that lets every ``scripts/*.py`` run under Snakemake ``script:`` and argparse.

Cluster summaries (peak, half-maximum heights, centre of mass) shared with the solver are in
``granular.cluster``; atomic output in ``granular.io``.
"""
