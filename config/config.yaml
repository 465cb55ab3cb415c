# Default configuration: the whole paper (Figs. 1-7 and the error-vs-run-time study)
# at reduced size, sized for `snakemake --cores 2` in <= 30 minutes on a 2-core machine.
# Validated at start-up against workflow/schemas/config.schema.yaml.
#
# Sweep values (nu, g, tc) are strings so that they become stable file names
# (results/runs/<scene>/nu0.870_...): write them exactly as you want them to appear.
# Adding a value to a list reruns only the new point (and the collection/figures
# that include it); changing a plotting option reruns only that plot.

results: results            # output root (runs, datasets, fits, figures, tables, logs, benchmarks)

budget:
  # Engine speed used to size the `runtime` resource of MD jobs and by
  # scripts/estimate_budget.py. Recalibrate on your machine after a first run:
  #   python scripts/estimate_budget.py config/config.yaml --from-runs results/runs
  collisions_per_cpu_second: 1.0e+6   # a run kind not listed below
  runtime_safety_factor: 3.0
  # measured in a default run (2026-12-23, fresh clone of 7df30dc, two jobs side by side on a
  # 2-core AMD EPYC shared with a benchmark for the first third): each kind's collisions over its
  # runs' engine CPU time (every eos, cooling and Helfand run; 8 of the 12 conduction runs, both
  # Leidenfrost cases, 7 of the 10 sweep runs)
  scene_collisions_per_cpu_second:
    eos: 1.47e+6            # the melting-region points (fluid, list rebuilds) are the slow ones
    cooling: 7.3e+5         # short runs: start-up and sampling weigh more
    conduction: 1.57e+6
    leidenfrost: 1.21e+6
    helfand: 1.75e+6
    leidenfrost_sweep: 8.2e+5   # N = 800 in a tall box: mostly gas
  # what precision costs, relative error = A (N x collisions per particle)^-alpha at each scene's
  # representative point (tables/error_vs_time.csv, columns A_collisions and alpha_collisions):
  # prices the runs measured to a target error (estimate_budget.py, the SLURM runtime requests)
  precision_laws:
    eos: {A: 50.0, alpha: 1.0}
    cooling: {A: 6.8, alpha: 0.67}
    conduction: {A: 164.0, alpha: 0.5}
  job_startup_seconds: 4.2          # median job wall time minus engine CPU time, same run
  postprocessing_cpu_seconds: 200   # collect, fit, table and plot jobs, same run

md:                         # options common to every MD run (scripts/simulate.py)
  blocks: 20                # block averages per run -> standard errors
  samples: 10               # samples per block
  checkpoint_every: 300     # wall seconds between checkpoints (a rerun resumes)
  threads: 1                # EDMD is sequential; 2 runs share the 2 cores

eos:                        # Fig. 1: elastic disks; Z from the collisional virial
  N: 2000
  aspect: "1"
  boundary: periodic        # periodic box, virial pressure; walls: two elastic walls (validation.eos_walls)
  equilibrate: 100          # collisions per particle, not measured
  # each run measures until Z's validated relative error is 1e-4 (the worst point of a fixed
  # 1000 collisions per particle had 2e-4), between 200 and 8000 collisions per particle
  target_error: 1.0e-4
  min_collisions: 200
  max_collisions: 8000
  seeds: [1]
  # 0.700 and 0.710 lie in the liquid-hexatic coexistence of hard disks (0.700-0.716)
  nu: ["0.700", "0.710", "0.720", "0.750", "0.780", "0.810", "0.840", "0.860", "0.875",
       "0.885", "0.893", "0.898", "0.902", "0.905"]
  start: triangular         # square: a square lattice in the same box (melts at once), the other side
  # the melting region relaxes slowly: both starts forget their start within ~2000 collisions per
  # particle, but Z then wanders by ~1% over 1e4 (the coexisting phases' share), so one run's error
  # is ~3x too small: 4 seeds each, the error from their scatter (docs/validation.md); ~10 CPU min.
  # A point's own length wins over the section's target: these are fixed-length runs
  by_nu:
    "0.700": {equilibrate: 2500, collisions: 10000, seeds: [1, 2, 3, 4]}
    "0.710": {equilibrate: 2500, collisions: 10000, seeds: [1, 2, 3, 4]}
    "0.720": {equilibrate: 2500, collisions: 10000, seeds: [1, 2, 3, 4]}
  # the same box by event-chain Monte Carlo (scripts/ecmc_pressure.py): Z from an algorithm that shares
  # only the model with the EDMD engine (tables/eos_ecmc.csv, Fig. 1, docs/validation.md); a sweep is N
  # chains of sqrt(N)/4 diameters (~12 CPU s per 100 sweeps at 0.75, ~7x that at 0.885, where Z is 7x
  # larger and so are the lifts); the seeds' scatter checks the block errors; ~6 CPU min in all. The
  # points where the published references and the MD part; "0.810" and "0.885" (where they agree; ~2 CPU
  # min more with "0.885": {sweeps: 20, equilibrate: 10}) were measured too (docs/validation.md)
  ecmc:
    nu: ["0.700", "0.710", "0.720", "0.750"]
    sweeps: 60
    equilibrate: 30
    seeds: [1, 2, 3, 4]
    by_nu:
      # the melting region: from the crystal the box melts within ~50 sweeps, then Z wanders by ~2% over
      # ~100 sweeps (the coexisting phases' share), so the seeds' scatter is the error there
      "0.700": {sweeps: 200, equilibrate: 100}
      "0.710": {sweeps: 200, equilibrate: 100}
      "0.720": {sweeps: 200, equilibrate: 100}

cooling:                    # Fig. 2: homogeneous cooling, Haff's law
  N: 2000
  r: "0.99999"
  T0: "1"
  equilibrate: 100
  target_error: 5.0e-4      # I's relative error (a fixed 2000 collisions per particle gave 2e-4 to 7e-4)
  min_collisions: 400
  max_collisions: 8000
  seeds: [1]
  nu: ["0.720", "0.750", "0.780", "0.810", "0.840", "0.860", "0.875", "0.890", "0.900"]

conduction:                 # Figs. 3-4: two thermal walls under gravity
  N: 4000
  r: "0.99999"
  T_hot: "3"
  T_cold: "1"
  aspect: "1"
  equilibrate: 2000         # the cap: ~ H^2 collisions per particle relax the temperature profile, and
  equilibration: detect     # it ends once both walls' fluxes are drift-free and balance the bulk loss
  target_error: 0.04        # kappa's relative error (a fixed 8000 collisions per particle gave 2.4% to 5%)
  min_collisions: 2000
  max_collisions: 16000
  bin_width: 1.0           # profile bins of 1 d (the engine's --bin-width)
  seeds: [1]
  nu: ["0.750", "0.800", "0.820", "0.840", "0.860", "0.870", "0.880", "0.890", "0.898", "0.904"]
  # gravity per point; a point not listed gets g from the hydrostatic gravity rule (docs/conventions.md)
  # g = Z(nu) (T_hot - T_cold) / (m H), derived by scripts/simulate.py
  g: {}
  fig3_nu: "0.870"          # the point whose T^1.5(y) Fig. 3 shows
  lengths_by_N:             # bigger boxes relax more slowly (~H^2): finite-size runs (validation)
    "10000": {equilibrate: 3000, collisions: 8000}   # a size's own length wins over the target
    "40000": {equilibrate: 6000, collisions: 10000}

helfand:                    # Fig. 4, second method: equilibrium kappa from the energy's Einstein-Helfand
                            # moment in an elastic periodic box (no walls, no gravity); error from the seeds
  N: 1000                   # the relative error at a given run length does not depend on N
  equilibrate: 100
  collisions: 5000          # ~2.5 CPU min for the whole sweep (5 nu x 3 seeds)
  blocks: 4                 # each block (1250 collisions per particle) must hold the lag window
  samples: 1250             # samples of G per block: one per collision per particle
  lag_min: 10               # fit window of the mean-squared increment, in collisions per particle:
  lag_max: 50               # past the collisional part's correlation, short of the noisy long lags
  seeds: [1, 2, 3]
  nu: ["0.750", "0.800", "0.850", "0.870", "0.890"]

# analysis only: changing it reruns fits and figures, never MD. `window`: width of the T^1.5 fit
# region next to each wall, fraction of H; `skip`: diameters next to each wall left out of the fit.
# Unset, both are the estimator's (FIT_WINDOW, FIT_SKIP in scripts/granular/estimators/wallfit.py).
kappa_fit: {}

leidenfrost:                # Figs. 5-7: thermal wall below, elastic lid, gravity
  equilibrate: 15000        # collisions per particle; the wall-temperature feedback samples it
  collisions: 45000
  samples: 1000             # per block (md.samples is 10): T_b comes from the few gas disks in the
                            # first bin, so its error falls with the number of samples up to about one
                            # per 3 collisions per particle (the bin's occupants renew), not with length alone
  bin_width: 2.0            # 2 d: the first bin (T_b) holds enough gas particles
  F_tol: 0.01               # the feedback adjusts T_wall until F is within 1% or its own error
  cases:
    # R, F, f are the paper's hydrodynamic parameters; H = sqrt(R/(1-r)), nu = f nu_c;
    # a smaller N than the paper's keeps (R, F, f) and narrows the box (L = N pi/4 / (nu H)).
    # The run finds the wall temperature whose gas temperature next to the wall, T_b, gives
    # F = g H / T_b; a case may instead fix it with T_wall: "..." (no feedback).
    fig5:
      R: "289.3066"
      F: "0.6793"
      f: "0.5543"
      g: "1"
      r: "0.98815"
      N: 3000
      tc: ["0"]
      seeds: [1]
    fig7:
      R: "360"
      F: "0.1414"
      f: "0.433"
      g: "0.00067"
      r: "0.992"
      N: 3000
      tc: ["0"]
      seeds: [1]
  snapshot_case: fig7       # Fig. 6 draws the final configuration of this case
  oscillation_segments: 6   # segments of the centre-of-mass series for its spectrum (jackknife errors)
  sweeps:
    # Leidenfrost states along F at fixed (R, f) (the gravity sweep: F = m g H / T_b) and along R
    # at fixed (F, f): MD runs (box from R, f, r, N; T_wall by feedback) against hydrodynamic
    # solutions on a grid of hydro_points values spanning the sweep, with the values where the
    # cluster detaches from the lid and where the density inversion vanishes. A small box
    # (R = 100: H = 112, L = 14 d at N = 800) and short runs keep the default cheap.
    F:
      R: "100"
      f: "0.433"
      r: "0.992"
      N: 800
      values: ["0.15", "0.25", "0.4", "0.7", "1.2"]
      equilibrate: 5000
      collisions: 10000
      samples: 500
      seeds: [1]
      hydro_points: 16
    R:
      F: "0.4"
      f: "0.433"
      r: "0.992"
      N: 800
      values: []            # e.g. ["50", "100", "200"]: a sweep over R is a config change
      equilibrate: 5000
      collisions: 10000
      samples: 500
      seeds: [1]
      hydro_points: 16

error_vs_time:              # what precision costs (one figure, one table; docs/precision.md)
  fractions: [0.05, 0.08, 0.12, 0.2, 0.3, 0.5, 0.7, 1.0]   # prefixes of each run's measurement
  replicas:                 # independent seeds of each representative point: the true error along the curve
    eos: 3
    cooling: 3
    conduction: 3
    leidenfrost: 3          # at the F sweep's point below (N = 800, ~40 CPU s a run)
  points:                   # the representative point of each scene
    eos: "0.885"
    cooling: "0.875"
    conduction: "0.870"
    helfand: "0.850"        # its sweep's three seeds
    ecmc: "0.750"           # its four seeds
    leidenfrost: "F=0.4"    # a point of the F sweep (a case name, e.g. fig7, works too)
  solver_levels: 5          # solver accuracy levels for the solver's error against solve time

validation:                 # the validation report: `snakemake --cores 2 validation` (docs/validation.md)
  finite_size:              # the default size is the sweep's own run; these add bigger boxes
    eos: {nu: ["0.750", "0.810", "0.885"], N: [8000, 32000]}
    conduction: {nu: ["0.800", "0.890"], N: [10000, 40000]}   # 40000: the paper's size, ~15 CPU min per run
    leidenfrost: {fig5: [10000], fig7: [7500]}                # the paper's boxes (H/L = 1.5625 and 3)
    helfand: {nu: ["0.800", "0.890"], N: [4000, 16000]}       # every helfand seed; ~20 CPU min in all
  tc: {case: fig7, tc: ["0.001"]}    # Fig. 7 again with the TC model on (t_c in d sqrt(m / T_ref))
  restitution: {r: ["0.9999"], cooling: "0.875", conduction: "0.870"}   # against the sweeps' r = 0.99999
  equilibrium_r: "0.999999999"      # cooling runs this close to elastic are the equilibrium reference
  eos_walls: {nu: ["0.810", "0.885"]}   # the wall pressure at these points, against the virial
  replicas:                 # independent replicas at one point per scene: their scatter against the claimed errors
    eos: {point: "0.885", n: 8}
    eos_walls: {point: "0.885", n: 8}   # the wall measurement's error bars (cross-check, not Fig. 1)
    cooling: {point: "0.875", n: 8}
    conduction: {point: "0.870", n: 24}   # 24: the ratio's 95% interval (0.71-1.29) inside the 0.7-1.4 band; ~60 CPU s each
    leidenfrost: {case: fig7, n: 4}   # ~10 CPU min per run
  fit_windows: [0.1, 0.15, 0.2, 0.25, 0.3, 0.35]   # kappa wall-fit windows (fraction of H) to compare
  fit_skips: [0.0, 1.0, 2.0, 3.0, 4.0]             # diameters left out next to the wall

plots:                      # plotting options: a change reruns only that figure
  common:
    dpi: 150
    width: 6.0              # inches
    height: 4.5
  fig1: {}
  fig2: {}
  fig3: {}
  fig4: {inset: true}      # the paper's layout, the zoom inside the main axes (false: a panel beside them)
  fig5: {logT: true, inset: true}   # the paper's layout, n(y) inside the T(y) axes (false: side by side)
  fig6: {max_height: null}  # crop the snapshot at this height (d); null = whole box
  fig7: {logT: true, inset: true}
  error_vs_time: {}
