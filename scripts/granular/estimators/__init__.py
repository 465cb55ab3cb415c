"""Estimators of MD measurements: numpy and scipy only, used by the scenes (to fill a run's
output) and by the analysis (to refit runs and combine them), so both compute a number the same way.

Modules (one job each):
- ``blocks``: block means and their errors, rates of cumulative counters, the blocking analysis,
  the increment-variance error of a rate.
- ``linefit``: the least-squares straight line (with and without errors).
- ``wallfit``: the thermal-wall kappa estimator (``wall_kappa``): T^1.5 slope near each wall, the
  wall's flux carried to the window, jackknife errors.
- ``helfand``: equilibrium kappa from the energy's Einstein-Helfand moment.
- ``replicas``: replicas of one point combined; their scatter against the claimed errors.
- ``precision``: a measurement's error on growing prefixes, its cost law err = A t^-alpha, the
  stopping rule of a run with a target error, and stationarity tests for equilibration.
"""
