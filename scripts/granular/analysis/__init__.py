"""Analysis of MD runs: collection into datasets, closure fits, seeds combined, the validation
checks, per-scene tables and error-against-run-time studies (the estimators themselves are in
``granular.estimators``; the workflow's plumbing in ``granular.workflow``).

Modules (one job each):
- ``runio``: read one run netCDF (attributes, scalars, profiles) and CPU-time bookkeeping.
- ``collect``: gather a scene's runs into one xarray dataset with coords (nu, g, seed).
- ``wallfit``: the thermal-wall kappa estimator applied to run files and collected datasets.
- ``helfand``: the equilibrium kappa's seeds combined per point, their scatter checked.
- ``kappa_fit``: Eq. (5) with its dense-branch coefficients free, and the fixed form.
- ``combine``: the seeds of each sweep point of a per-run table combined into one row.
- ``leidenfrost``: (R, F, f) of a Leidenfrost run and the box of a case at any N.
- ``leidenfrost_sweep``: MD against hydrodynamics along a sweep of F or R.
- ``oscillation``: the levitating cluster's centre-of-mass spectrum and its effect on profiles.
- ``validation``: the validation report's checks, one function per check.
- ``tables``: per-scene tables (value, error, closure, deviation, collisions, CPU s).
- ``error_time``: standard error against CPU time from block averages of growing prefixes.

Cluster summaries (peak, half-maximum heights, centre of mass) shared with the solver are in
``granular.cluster``; atomic output in ``granular.io``.
"""
