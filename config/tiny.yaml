# Tiny configuration for the tests (tests/workflow/) and CI: every rule,
# figure, dataset and table is produced end to end in a few minutes on 2 cores.
# Sizes are far too small for physics; this config checks the machinery only.
# The Leidenfrost cases use a small R (so that a few hundred disks fill a box
# a dozen diameters wide); their F and f are the paper's.

results: results

budget:
  collisions_per_cpu_second: 1.0e+6
  runtime_safety_factor: 3.0

md:
  blocks: 10
  samples: 5
  checkpoint_every: 300
  threads: 1

eos:
  N: 200
  aspect: "1"
  equilibrate: 20
  collisions: 100
  seeds: [1]
  nu: ["0.750", "0.880"]
  ecmc: {nu: ["0.750"], sweeps: 4, equilibrate: 1, blocks: 4, seeds: [1, 2]}

cooling:
  N: 200
  r: "0.99999"
  T0: "1"
  equilibrate: 20
  target_error: 1.0e-3      # measured to a precision: the target-error path runs end to end
  min_collisions: 100
  max_collisions: 400
  seeds: [1]
  nu: ["0.750", "0.880"]

conduction:
  N: 300
  r: "0.99999"
  T_hot: "3"
  T_cold: "1"
  aspect: "1"
  equilibrate: 200
  equilibration: detect     # the detected equilibration runs end to end
  collisions: 400
  bin_width: 1.0           # profile bins of 1 d (the engine's --bin-width)
  seeds: [1]
  nu: ["0.800", "0.870"]
  g: {"0.800": "0.30"}   # one given g, one from the hydrostatic gravity rule (docs/conventions.md): both code paths run
  fig3_nu: "0.870"

helfand:
  N: 200
  equilibrate: 20
  collisions: 400
  blocks: 4
  samples: 100
  lag_min: 5
  lag_max: 20
  seeds: [1, 2]
  nu: ["0.800"]

kappa_fit:
  window: 0.3
  skip: 1.0

leidenfrost:
  equilibrate: 300
  collisions: 600
  bin_width: 1.0           # profile bins of 1 d (the engine's --bin-width)
  F_tol: 0.01
  probe_samples: 40
  oscillation_segments: 2
  cases:
    fig5:                  # a fixed wall temperature: the override path
      R: "20"
      F: "0.6793"
      f: "0.5543"
      g: "1"
      r: "0.98815"
      N: 300
      T_wall: "60"
      tc: ["0"]
      seeds: [1]
    fig7:                  # the wall temperature by feedback on F
      R: "20"
      F: "0.1414"
      f: "0.433"
      g: "0.0028"
      r: "0.992"
      N: 300
      tc: ["0"]
      seeds: [1]
  snapshot_case: fig7
  sweeps:
    F:
      R: "20"
      f: "0.433"
      r: "0.992"
      N: 200
      values: ["0.3", "0.6"]
      equilibrate: 200
      collisions: 300
      samples: 5
      seeds: [1]
      hydro_points: 4
    R:
      F: "0.4"
      f: "0.433"
      r: "0.992"
      N: 200
      values: []            # off: the sweep over R shares every rule with the one over F
      equilibrate: 200
      collisions: 300
      samples: 5
      seeds: [1]
      hydro_points: 4

error_vs_time:
  fractions: [0.3, 0.5, 1.0]
  replicas: 2
  points:
    eos: "0.880"
    cooling: "0.880"
    conduction: "0.870"
    leidenfrost: fig7
  solver_levels: 3

validation:
  finite_size:
    eos: {nu: ["0.880"], N: [400]}
    conduction: {nu: ["0.870"], N: [600]}
    leidenfrost: {fig7: [400]}
    helfand: {nu: ["0.800"], N: [400]}
  tc: {case: fig7, tc: ["0.001"]}
  restitution: {r: ["0.9999"], cooling: "0.880", conduction: "0.870"}
  equilibrium_r: "0.999999999"
  eos_walls: {nu: ["0.880"]}
  replicas:
    eos: {point: "0.880", n: 3}
    cooling: {point: "0.880", n: 2}
    conduction: {point: "0.870", n: 2}
    leidenfrost: {case: fig7, n: 2}
  fit_windows: [0.2, 0.3]
  fit_skips: [1.0, 2.0]

plots:
  common:
    dpi: 80
    width: 6.0
    height: 4.5
  fig1: {}
  fig2: {}
  fig3: {}
  fig4: {inset: true}
  fig5: {logT: true, inset: true}
  fig6: {max_height: null}
  fig7: {logT: true, inset: true}
  error_vs_time: {}
