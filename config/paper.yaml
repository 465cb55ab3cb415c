# The paper's sizes: N = 40000 for Figs. 3-4 and the paper's N for Figs. 5-7
# (10000 and 7500, with the paper's H/L = 1.5625 and 3). The paper does not give
# N for Figs. 1-2; 10000 disks are used. Run lengths follow from the precision each
# figure needs (docs/precision.md, "The paper's precision"): Z to 1e-4, I to 1e-3 and kappa
# to 2% per point, each run measuring until it gets there; equilibration ends when the
# scene's stationarity test passes. Estimate the cost first:
#   python scripts/estimate_budget.py config/paper.yaml
# then run it on 2 cores, figure by figure (`snakemake --cores 2 --configfile
# config/paper.yaml fig4`), or on a cluster:
#   snakemake --configfile config/paper.yaml --profile profiles/slurm
# Results go to results/paper/ so they do not overwrite the default run.
#
# Only what differs from config/config.yaml is written here (sizes, lengths, sweep
# points, seeds); everything else is inherited (docs/workflow.md: mappings merge key by
# key, lists and values replace, null removes a key).
extends: config.yaml

results: results/paper

budget:
  runtime_safety_factor: 3.0  # a cluster node may be twice as slow per core as the machine measured
  # each kind's collisions over its runs' engine CPU time in this config's full run (fce698a, the
  # engine of 1ce8f8f; 2-core AMD EPYC), times the engine's speed-up over 1ce8f8f measured side by
  # side at the default size (benchmarks/engine_speed.py --baseline at a283696: eos 1.31, cooling
  # 1.57, conduction 1.44, leidenfrost 1.18 (Fig. 7, the slower case), helfand 1.38, the sweep 1.12
  # (its slowest F)); benchmarks/engine_speed.py at the paper's sizes (a283696) gives within 5 % the
  # same for conduction, leidenfrost and helfand, and 1.4-1.6x more for eos and cooling, whose
  # short runs spend more outside the event loop than its timed chunks do. At the paper's size eos
  # and cooling (N = 10044, above the look-ahead's threshold since 6223d13) gain 1.08 more, measured
  # on against off (studies/engine_look_ahead.md); Fig. 7, the leidenfrost rate, stays below it.
  # Shells sized for 8 list neighbours, not 5 (studies/engine_list_target.md), gain the paper's Fig. 7
  # box 1.10 and its sweep (F = 0.2) 1.07; the dense scenes, which rebuild no lists, nothing
  scene_collisions_per_cpu_second:
    eos: 1.44e+6
    cooling: 1.70e+6
    conduction: 1.36e+6
    leidenfrost: 1.34e+6
    helfand: 1.99e+6
    leidenfrost_sweep: 1.31e+6
  # kappa's law at N = 40000 (nu = 0.870, one run measured to 2%: rel. error 1.7% after 11190
  # collisions per particle): the walls' fluxes are noisier relative to the flux in a taller box, so
  # the default box's law would price these runs 5x too cheap
  precision_laws:
    conduction: {A: 33525.0, alpha: 0.723}
  detected_equilibration:
    conduction: 0.23          # the same run: stationary after 4501 of its 20000 collisions per particle

md:
  checkpoint_every: 600

eos:                        # Fig. 1: Z to 1e-4 resolves the 0.01% agreement with the hard-disk references
  N: 10000
  equilibrate: 200
  target_error: 1.0e-4
  min_collisions: 200
  max_collisions: 4000
  by_nu: null               # the default's melting-region points (N = 2016) are not in this sweep
  nu: ["0.720", "0.740", "0.760", "0.780", "0.800", "0.820", "0.840", "0.850", "0.860", "0.870",
       "0.875", "0.880", "0.885", "0.890", "0.893", "0.896", "0.898", "0.900", "0.902", "0.903",
       "0.904", "0.905"]
  # ECMC at the paper's N (10000), in the boxes of four of the sweep's points; ~5x the default's cost per sweep
  # ECMC at the paper's N (10000) where the published references disagree (the melting region and just
  # above); at higher density the virial agrees with them to 0.01% and ECMC costs most there (Z is large)
  ecmc:
    nu: ["0.720", "0.760", "0.800"]
    sweeps: 50
    seeds: [1, 2]
    by_nu: {"0.700": null, "0.710": null, "0.720": {sweeps: 150, equilibrate: 100}}

cooling:                    # Fig. 2: I to 1e-3 resolves Eq. 4's 0.3% agreement with the MD
  N: 10000
  equilibrate: 200
  target_error: 1.0e-3
  min_collisions: 200
  max_collisions: 4000
  nu: ["0.720", "0.750", "0.780", "0.810", "0.840", "0.860", "0.870", "0.880", "0.890", "0.895",
       "0.900", "0.903"]

conduction:                 # Figs. 3-4: kappa to 2% per point (Eq. 5's deviations from the MD are 5-10%)
  N: 40000
  equilibrate: 20000          # the cap; equilibration: detect (inherited) ends it when the fluxes settle
  target_error: 0.02
  min_collisions: 2000
  max_collisions: 30000       # a point that needs more stops here and reports the precision it reached
  nu: ["0.750", "0.800", "0.820", "0.840", "0.860", "0.870", "0.880", "0.890", "0.898", "0.904"]
  # the paper's quoted g (the rule gives 0.114, 0.52, 6.71 at these nu)
  g: {"0.750": "0.115", "0.870": "0.5", "0.904": "6.88"}
  lengths_by_N: null          # the default's shorter lengths for N = 40000 would override the above

helfand:                    # equilibrium kappa (Einstein-Helfand moment), periodic box
  N: 4000
  equilibrate: 100
  collisions: 10000
  blocks: 4
  samples: 2500
  lag_min: 10
  lag_max: 50
  seeds: [1, 2, 3, 4]
  nu: ["0.750", "0.800", "0.850", "0.870", "0.890", "0.900"]

leidenfrost:                  # Figs. 5-7: F to 1% (the feedback, F_tol) with detected equilibration
  equilibrate: 30000          # the cap; the feedback's error of F falls as 1/sqrt(equilibration)
  equilibration: detect
  collisions: 40000           # T_b to ~0.5% at the paper's N (0.7% at N = 3000 after 45000 in the default)
  cases:
    fig5: {N: 10000}
    fig7: {N: 7500}
  sweeps:
    F:                        # at the Fig. 7 case's (R, f), in a box of 3000 disks (H/L = 7.5)
      R: "360"
      N: 3000
      values: ["0.06", "0.08", "0.1", "0.1414", "0.2", "0.3", "0.5", "0.8"]
      equilibrate: 15000
      collisions: 20000
      samples: 1000
    R:                        # not a figure of the paper: set values (e.g. ["100", "200", "360", "500"]) to run it
      F: "0.1414"
      N: 3000
      values: []
      equilibrate: 15000
      collisions: 20000
      samples: 1000

error_vs_time:
  replicas: 3
  points:
    cooling: "0.870"
    helfand: "0.870"
    ecmc: "0.800"
    leidenfrost: "F=0.1414"   # the Fig. 7 state in the sweep's box: three seeds for the replica check
  solver_levels: 7

validation: null              # the default's validation sizes refer to the default sweeps

plots:
  common:
    dpi: 200
