$schema: "https://json-schema.org/draft/2020-12/schema"
title: granular-leidenfrost workflow configuration
description: >
  Structure, types and defaults of config/*.yaml. Every object forbids unknown keys, so a
  typo in a key stops the workflow naming the key. Each default is written once: here
  (`default:`) when only the workflow uses it, else in the code, which `default_from:` names
  (a scene's, an estimator's or a command's default); granular.workflow.configs.load and the
  Snakefile's validation fill both in. Sweep values are decimal
  strings (stable file names); their physical ranges (nu < nu_c, 0 < r <= 1, ...)
  are checked after this schema by granular.analysis.config_check with messages
  naming the offending entry.
type: object
additionalProperties: false
required: [results, budget, md, eos, cooling, conduction, kappa_fit, leidenfrost, error_vs_time, plots]

$defs:
  decimal:
    description: a positive decimal number written as a string, e.g. "0.870" or "1e-4"
    type: string
    pattern: "^[0-9]*\\.?[0-9]+([eE][-+]?[0-9]+)?$"
  decimal_list:
    type: array
    items: {$ref: "#/$defs/decimal"}
    minItems: 1
    uniqueItems: true
  count:
    description: a positive integer (particles, seeds)
    type: integer
    minimum: 1
  length:
    description: collisions per particle
    type: number
    exclusiveMinimum: 0
  target_error:
    description: "measure each run until the headline's relative standard error is at most this, instead of a fixed length (collisions); max_collisions is then required (docs/precision.md)"
    type: number
    exclusiveMinimum: 0
    exclusiveMaximum: 1
  cost_law:
    type: object
    additionalProperties: false
    required: [A, alpha]
    properties:
      A: {type: number, exclusiveMinimum: 0}
      alpha: {type: number, exclusiveMinimum: 0}
  equilibration:
    description: "fixed: equilibrate for `equilibrate`; detect: until the scene's stationarity test passes, at most `equilibrate` (docs/precision.md)"
    enum: [fixed, detect]
    default_from: granular.scenes.base.COMMON_DEFAULTS.equilibration
  seeds:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 1
    uniqueItems: true
  range:
    oneOf:
      - type: "null"
      - type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
  size_study:
    description: extra system sizes at a few area fractions (each nu must be in the scene's sweep)
    type: object
    additionalProperties: false
    required: [nu, N]
    properties:
      nu: {$ref: "#/$defs/decimal_list"}
      N: {type: array, items: {type: integer, minimum: 1}, minItems: 1, uniqueItems: true}
  replica_point:
    type: object
    additionalProperties: false
    required: [point, n]
    properties:
      point: {$ref: "#/$defs/decimal"}
      n: {type: integer, minimum: 2, description: "replicas (enough for the report's band of scatter over claimed error: docs/validation.md)"}
  leidenfrost_sweep_common: &lf_sweep
    type: object
    additionalProperties: false
    required: [f, r, N, values, collisions]
    properties: &lf_sweep_props
      f: {$ref: "#/$defs/decimal"}
      r: {$ref: "#/$defs/decimal"}
      g: {$ref: "#/$defs/decimal", description: "gravity (default F / H: T_b = 1)"}
      N: {$ref: "#/$defs/count"}
      values:
        description: the swept parameter's values (decimal strings; empty = no MD runs of this sweep)
        type: array
        items: {$ref: "#/$defs/decimal"}
        uniqueItems: true
      equilibrate: {type: number, minimum: 0, description: "collisions per particle (default: leidenfrost.equilibrate)"}
      equilibration: {enum: [fixed, detect], description: "default: leidenfrost.equilibration"}
      collisions: {$ref: "#/$defs/length"}
      samples: {type: integer, minimum: 1, description: "samples per block (default: leidenfrost.samples, else md.samples)"}
      seeds: {$ref: "#/$defs/seeds", default: [1]}
      hydro_points: {type: integer, minimum: 3, default: 24, description: "hydrodynamic solutions across the sweep"}
  leidenfrost_sweep_F:
    <<: *lf_sweep
    required: [R, f, r, N, values, collisions]
    properties:
      <<: *lf_sweep_props
      R: {$ref: "#/$defs/decimal"}
  leidenfrost_sweep_R:
    <<: *lf_sweep
    required: [F, f, r, N, values, collisions]
    properties:
      <<: *lf_sweep_props
      F: {$ref: "#/$defs/decimal"}
  plot_options:
    type: object
    description: options of one figure (docs/workflow.md); unknown keys are typos
    additionalProperties: false
    properties:
      inset: {type: boolean, description: "Fig. 4: inset with MD vs Eq. 5; Figs. 5, 7: n(y) inset"}
      logT: {type: boolean, description: "Figs. 5, 7: logarithmic temperature axis"}
      max_height:
        description: "Fig. 6: crop the snapshot at this height (d); null = whole box"
        oneOf: [{type: "null"}, {type: number, exclusiveMinimum: 0}]
      xlim: {$ref: "#/$defs/range"}
      ylim: {$ref: "#/$defs/range"}
      legend_loc: {type: string}

properties:
  results:
    type: string
    minLength: 1
    description: output root directory
  budget:
    type: object
    additionalProperties: false
    required: [collisions_per_cpu_second]
    properties:
      collisions_per_cpu_second: {type: number, exclusiveMinimum: 0}
      runtime_safety_factor: {type: number, minimum: 1, default: 3.0}
      scene_collisions_per_cpu_second:
        description: measured rate of each scene (benchmarks/engine_speed.py); a scene not listed uses collisions_per_cpu_second
        type: object
        additionalProperties: false
        properties:
          eos: {type: number, exclusiveMinimum: 0}
          cooling: {type: number, exclusiveMinimum: 0}
          conduction: {type: number, exclusiveMinimum: 0}
          leidenfrost: {type: number, exclusiveMinimum: 0}
          helfand: {type: number, exclusiveMinimum: 0}
          leidenfrost_sweep: {type: number, exclusiveMinimum: 0}
      precision_laws:
        description: "each scene's measured cost law, relative error = A (N x collisions per particle)^-alpha at its representative point (scripts/error_vs_time.py's laws table, column A_collisions / alpha_collisions): prices the runs measured to a target error (estimate_budget.py, SLURM runtime requests)"
        type: object
        additionalProperties: false
        properties:
          eos: {$ref: "#/$defs/cost_law"}
          cooling: {$ref: "#/$defs/cost_law"}
          conduction: {$ref: "#/$defs/cost_law"}
          helfand: {$ref: "#/$defs/cost_law"}
      detected_equilibration:
        description: "the share of its cap a detected equilibration used in a measured run, per scene (the run's equilibration_collisions_per_particle over its cap): prices detect-mode runs in estimate_budget.py; a scheduler's request keeps the whole cap"
        type: object
        additionalProperties: false
        properties:
          eos: {type: number, exclusiveMinimum: 0, maximum: 1}
          cooling: {type: number, exclusiveMinimum: 0, maximum: 1}
          conduction: {type: number, exclusiveMinimum: 0, maximum: 1}
          leidenfrost: {type: number, exclusiveMinimum: 0, maximum: 1}
          helfand: {type: number, exclusiveMinimum: 0, maximum: 1}
      ecmc_lifts_per_cpu_second:
        description: speed of the event-chain Monte Carlo runs (eos.ecmc) for estimate_budget.py (measured 3.5e6-3.9e6 at N = 2016, nu = 0.75-0.885)
        type: number
        exclusiveMinimum: 0
        default: 3.5e+6
      job_startup_seconds:
        description: measured start-up and output cost of one MD job (interpreter, numba cache, netCDF), added by estimate_budget.py
        type: number
        minimum: 0
        default: 5.0
      postprocessing_cpu_seconds:
        description: measured CPU time of the collect, fit, table and plot jobs of `all`, added by estimate_budget.py
        type: number
        minimum: 0
        default: 240.0
  md:
    type: object
    additionalProperties: false
    properties:
      blocks: {type: integer, minimum: 2, default_from: granular.scenes.base.COMMON_DEFAULTS.blocks}
      samples: {type: integer, minimum: 1, default_from: granular.scenes.base.COMMON_DEFAULTS.samples}
      checkpoint_every: {type: number, exclusiveMinimum: 0, default: 300}
      threads: {type: integer, minimum: 1, default: 1}
  eos:
    type: object
    additionalProperties: false
    required: [N, nu, seeds]
    properties:
      N: {$ref: "#/$defs/count"}
      aspect: {$ref: "#/$defs/decimal", default_from: granular.scenes.eos.EquationOfState.defaults.aspect}
      boundary:
        description: "periodic: Z from the collisional virial in a periodic box (Fig. 1); walls: from the momentum given to two elastic walls"
        enum: [periodic, walls]
        default_from: granular.scenes.eos.EquationOfState.defaults.boundary
      start:
        description: "initial positions of the periodic runs: triangular (the strain-free crystal) or square (a square lattice in the same box, which melts at once: the state approached from the disordered side)"
        enum: [triangular, square]
        default_from: granular.scenes.eos.EquationOfState.defaults.start
      equilibrate: {type: number, minimum: 0, default: 100}
      collisions: {$ref: "#/$defs/length"}
      target_error: {$ref: "#/$defs/target_error"}
      min_collisions: {$ref: "#/$defs/length", description: "with target_error: the shortest measurement (default 2% of max_collisions)"}
      max_collisions: {$ref: "#/$defs/length", description: "with target_error: the longest measurement"}
      equilibration: {$ref: "#/$defs/equilibration"}
      seeds: {$ref: "#/$defs/seeds"}
      nu: {$ref: "#/$defs/decimal_list"}
      by_nu:
        description: "points that relax slowly (the melting region): {nu: {equilibrate, collisions, seeds}}, each nu written as in eos.nu; what an entry omits is the section's"
        type: object
        default: {}
        additionalProperties:
          type: object
          additionalProperties: false
          minProperties: 1
          properties:
            equilibrate: {type: number, minimum: 0}
            collisions: {$ref: "#/$defs/length"}
            seeds: {$ref: "#/$defs/seeds"}
      ecmc:
        description: "the periodic box of the eos runs (same N, nu, aspect) sampled by event-chain Monte Carlo (scripts/ecmc_pressure.py): Z by an algorithm independent of the EDMD engine, in tables/eos_ecmc.csv and Fig. 1; a sweep is N chains of sqrt(N)/4 diameters; leave the section out for none"
        type: object
        additionalProperties: false
        required: [nu]
        properties:
          nu: {$ref: "#/$defs/decimal_list"}
          sweeps: {type: number, exclusiveMinimum: 0, default_from: granular.ecmc.SWEEPS, description: "measured sweeps per run"}
          equilibrate: {type: integer, minimum: 0, default_from: granular.ecmc.EQUILIBRATE, description: "sweeps discarded first"}
          blocks: {type: integer, minimum: 2, default_from: granular.ecmc.BLOCKS}
          seeds: {$ref: "#/$defs/seeds", default: [1]}
          by_nu:
            description: "per-point sweeps, equilibrate or seeds: {nu: {...}}, each nu written as in eos.ecmc.nu"
            type: object
            default: {}
            additionalProperties:
              type: object
              additionalProperties: false
              minProperties: 1
              properties:
                sweeps: {type: number, exclusiveMinimum: 0}
                equilibrate: {type: integer, minimum: 0}
                seeds: {$ref: "#/$defs/seeds"}
  cooling:
    type: object
    additionalProperties: false
    required: [N, nu, seeds]
    properties:
      N: {$ref: "#/$defs/count"}
      r: {$ref: "#/$defs/decimal", default_from: granular.scenes.cooling.FreeCooling.defaults.r}
      T0: {$ref: "#/$defs/decimal", default_from: granular.scenes.cooling.FreeCooling.defaults.T0}
      equilibrate: {type: number, minimum: 0, default: 100}
      collisions: {$ref: "#/$defs/length"}
      target_error: {$ref: "#/$defs/target_error"}
      min_collisions: {$ref: "#/$defs/length", description: "with target_error: the shortest measurement (default 2% of max_collisions)"}
      max_collisions: {$ref: "#/$defs/length", description: "with target_error: the longest measurement"}
      equilibration: {$ref: "#/$defs/equilibration"}
      seeds: {$ref: "#/$defs/seeds"}
      nu: {$ref: "#/$defs/decimal_list"}
  conduction:
    type: object
    additionalProperties: false
    required: [N, nu, seeds, fig3_nu]
    properties:
      N: {$ref: "#/$defs/count"}
      r: {$ref: "#/$defs/decimal", default_from: granular.scenes.conduction.HeatConduction.defaults.r}
      T_hot: {$ref: "#/$defs/decimal", default_from: granular.scenes.conduction.HeatConduction.defaults.T_hot}
      T_cold: {$ref: "#/$defs/decimal", default_from: granular.scenes.conduction.HeatConduction.defaults.T_cold}
      aspect: {$ref: "#/$defs/decimal", default_from: granular.scenes.conduction.HeatConduction.defaults.aspect}
      equilibrate: {type: number, minimum: 0, default: 2000}
      collisions: {$ref: "#/$defs/length"}
      target_error: {$ref: "#/$defs/target_error"}
      min_collisions: {$ref: "#/$defs/length", description: "with target_error: the shortest measurement (default 2% of max_collisions)"}
      max_collisions: {$ref: "#/$defs/length", description: "with target_error: the longest measurement"}
      equilibration: {$ref: "#/$defs/equilibration"}
      bins: {type: integer, minimum: 8, description: "profile bins (overrides bin_width)"}
      bin_width: {type: number, exclusiveMinimum: 0, description: "profile bin width in d"}
      seeds: {$ref: "#/$defs/seeds"}
      nu: {$ref: "#/$defs/decimal_list"}
      g:
        description: gravity per area fraction ("nu" -> "g"); missing points use the hydrostatic gravity rule (docs/conventions.md)
        type: object
        additionalProperties: {$ref: "#/$defs/decimal"}
        default: {}
      fig3_nu: {$ref: "#/$defs/decimal"}
      lengths_by_N:
        description: "run lengths for other system sizes (finite-size runs): {N: {equilibrate, collisions}}"
        type: object
        propertyNames: {pattern: "^[0-9]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [collisions]
          properties:
            equilibrate: {type: number, minimum: 0}
            collisions: {$ref: "#/$defs/length"}
  helfand:
    description: "Fig. 4, second method: equilibrium kappa from the energy's Einstein-Helfand moment (elastic periodic box)"
    type: object
    additionalProperties: false
    required: [N, nu, seeds]
    properties:
      N: {$ref: "#/$defs/count"}
      aspect: {$ref: "#/$defs/decimal", default_from: granular.scenes.helfand.EquilibriumConduction.defaults.aspect}
      equilibrate: {type: number, minimum: 0, default: 100}
      collisions: {$ref: "#/$defs/length"}
      target_error: {$ref: "#/$defs/target_error"}
      min_collisions: {$ref: "#/$defs/length", description: "with target_error: the shortest measurement (default 2% of max_collisions)"}
      max_collisions: {$ref: "#/$defs/length", description: "with target_error: the longest measurement"}
      equilibration: {$ref: "#/$defs/equilibration"}
      blocks: {type: integer, minimum: 2, description: "pieces of a run for its own (block) error; each must exceed lag_max"}
      samples: {type: integer, minimum: 1, description: "samples of G per block"}
      lag_min: {type: number, exclusiveMinimum: 0, default_from: granular.scenes.helfand.EquilibriumConduction.defaults.lag_min, description: "start of the lag window, collisions per particle"}
      lag_max: {type: number, exclusiveMinimum: 0, default_from: granular.scenes.helfand.EquilibriumConduction.defaults.lag_max, description: "end of the lag window, collisions per particle"}
      seeds: {$ref: "#/$defs/seeds"}
      nu: {$ref: "#/$defs/decimal_list"}
  kappa_fit:
    type: object
    additionalProperties: false
    properties:
      window: {type: number, exclusiveMinimum: 0, maximum: 0.5, default_from: granular.estimators.wallfit.FIT_WINDOW}
      skip: {type: number, minimum: 0, default_from: granular.estimators.wallfit.FIT_SKIP}
  leidenfrost:
    type: object
    additionalProperties: false
    required: [cases, collisions, snapshot_case]
    properties:
      equilibrate: {type: number, minimum: 0, default: 5000}
      equilibration: {$ref: "#/$defs/equilibration"}
      collisions: {$ref: "#/$defs/length"}
      samples: {type: integer, minimum: 1, description: "samples per block (overrides md.samples): T_b is a few particles per sample"}
      bins: {type: integer, minimum: 8, description: "profile bins (overrides bin_width)"}
      bin_width: {type: number, exclusiveMinimum: 0, description: "profile bin width in d"}
      F_tol: {type: number, exclusiveMinimum: 0, maximum: 0.5, default_from: granular.scenes.leidenfrost.Leidenfrost.defaults.F_tol,
              description: "the wall-temperature feedback's relative tolerance on F"}
      probe_samples: {type: integer, minimum: 20, description: "feedback samples of T_b per equilibration chunk"}
      snapshot_case: {type: string}
      oscillation_segments: {type: integer, minimum: 2, default_from: granular.analysis.oscillation.SEGMENTS,
                             description: "segments of the centre-of-mass series for its spectrum"}
      modes:
        description: "the oscillation against the linear theory (tables/leidenfrost_modes.csv, figures/leidenfrost_modes.png): the centre-of-mass mode of the static hydrodynamics at each case's run and along the sweep over F"
        type: object
        additionalProperties: false
        default: {}
        properties:
          points: {type: integer, minimum: 3, default_from: granular.analysis.leidenfrost_modes.CURVE_POINTS,
                   description: "theory points along the sweep over F"}
          viscosity_factor: {type: number, exclusiveMinimum: 1, default_from: granular.analysis.leidenfrost_modes.VISCOSITY_FACTOR,
                             description: "each viscosity scaled by this and its inverse: the theory's sensitivity"}
      cases:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [R, F, f, r, N, tc, seeds]
          properties:
            R: {$ref: "#/$defs/decimal"}
            F: {$ref: "#/$defs/decimal"}
            f: {$ref: "#/$defs/decimal"}
            g: {$ref: "#/$defs/decimal", description: "gravity (default F / H: T_b = 1)"}
            r: {$ref: "#/$defs/decimal"}
            N: {$ref: "#/$defs/count"}
            T_wall: {$ref: "#/$defs/decimal", description: "a fixed wall temperature (no feedback on F)"}
            tc: {$ref: "#/$defs/decimal_list"}
            seeds: {$ref: "#/$defs/seeds"}
      sweeps:
        description: Leidenfrost states along F at fixed (R, f) and along R at fixed (F, f)
        type: object
        additionalProperties: false
        properties:
          F: {$ref: "#/$defs/leidenfrost_sweep_F"}
          R: {$ref: "#/$defs/leidenfrost_sweep_R"}
  error_vs_time:
    description: "the standard error of each scene's headline quantities against CPU time at one representative point, from the tables' own estimators on growing prefixes of its runs; replica checks along the curves; the cost law err = A t^-alpha and the CPU time per target (docs/precision.md)"
    type: object
    additionalProperties: false
    required: [points]
    properties:
      fractions:
        description: prefix lengths (fractions of each run's measurement)
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
        minItems: 3
        default_from: granular.estimators.precision.PREFIX_FRACTIONS
      replicas:
        description: independent seeds at each representative point (one number, or per scene); the helfand and ecmc points use their sweep's seeds
        default: 1
        oneOf:
          - {type: integer, minimum: 1}
          - type: object
            additionalProperties: false
            properties:
              eos: {type: integer, minimum: 1}
              cooling: {type: integer, minimum: 1}
              conduction: {type: integer, minimum: 1}
              leidenfrost: {type: integer, minimum: 1}
      points:
        type: object
        additionalProperties: false
        required: [eos, cooling, conduction, leidenfrost]
        properties:
          eos: {$ref: "#/$defs/decimal"}
          cooling: {$ref: "#/$defs/decimal"}
          conduction: {$ref: "#/$defs/decimal"}
          helfand: {$ref: "#/$defs/decimal", description: "a point of helfand.nu (none: no helfand curve)"}
          ecmc: {$ref: "#/$defs/decimal", description: "a point of eos.ecmc.nu (none: no ECMC curve)"}
          leidenfrost:
            description: "a case of leidenfrost.cases, or a point of a Leidenfrost sweep written SWEEP=VALUE (e.g. F=0.4: cheap replicas)"
            type: string
      solver_levels: {type: integer, minimum: 2, default: 6}
  validation:
    description: the validation report (`snakemake validation`, docs/validation.md); its extra MD runs
    type: object
    additionalProperties: false
    properties:
      finite_size:
        type: object
        additionalProperties: false
        properties:
          eos: {$ref: "#/$defs/size_study"}
          conduction: {$ref: "#/$defs/size_study"}
          helfand: {$ref: "#/$defs/size_study"}
          leidenfrost:
            description: "Leidenfrost cases again at other N, {case: [N, ...]} (same R, F, f; the box widens with N)"
            type: object
            additionalProperties: {type: array, items: {type: integer, minimum: 1}, minItems: 1, uniqueItems: true}
      tc:
        description: Leidenfrost runs of one case at other TC times t_c (the case's own tc list is the reference)
        type: object
        additionalProperties: false
        required: [case, tc]
        properties:
          case: {type: string}
          tc: {$ref: "#/$defs/decimal_list"}
      restitution:
        description: cooling and conduction runs at other restitution coefficients (quasi-elastic limit)
        type: object
        additionalProperties: false
        required: [r, cooling, conduction]
        properties:
          r: {$ref: "#/$defs/decimal_list"}
          cooling: {$ref: "#/$defs/decimal"}
          conduction: {$ref: "#/$defs/decimal"}
      equilibrium_r:
        description: restitution of the (effectively elastic) cooling runs that give the equilibrium density fluctuations
        $ref: "#/$defs/decimal"
      eos_walls:
        description: eos runs between elastic walls at these sweep points (the wall pressure as a cross-check of the virial)
        type: object
        additionalProperties: false
        required: [nu]
        properties:
          nu: {$ref: "#/$defs/decimal_list"}
          collisions: {$ref: "#/$defs/length", default: 1000, description: "measured collisions per particle (the wall measurement has a fixed length even where eos is measured to a precision)"}
      replicas:
        description: "independent replicas (seeds) at one point per scene: replica scatter against the claimed standard errors"
        type: object
        additionalProperties: false
        properties:
          eos: {$ref: "#/$defs/replica_point"}
          eos_walls: {$ref: "#/$defs/replica_point"}
          cooling: {$ref: "#/$defs/replica_point"}
          conduction: {$ref: "#/$defs/replica_point"}
          leidenfrost:
            type: object
            additionalProperties: false
            required: [case, n]
            properties:
              case: {type: string}
              n: {type: integer, minimum: 2}
      fit_windows: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 0.5}, minItems: 1}
      fit_skips: {type: array, items: {type: number, minimum: 0}, minItems: 1}
  plots:
    type: object
    additionalProperties: false
    properties:
      common:
        type: object
        additionalProperties: false
        properties:
          dpi: {type: integer, minimum: 30, default_from: granular.plotting.style.DPI}
          width: {type: number, exclusiveMinimum: 0, default_from: granular.plotting.style.WIDTH}
          height: {type: number, exclusiveMinimum: 0, default_from: granular.plotting.style.HEIGHT}
      fig1: {$ref: "#/$defs/plot_options"}
      fig2: {$ref: "#/$defs/plot_options"}
      fig3: {$ref: "#/$defs/plot_options"}
      fig4: {$ref: "#/$defs/plot_options"}
      fig5: {$ref: "#/$defs/plot_options"}
      fig6: {$ref: "#/$defs/plot_options"}
      fig7: {$ref: "#/$defs/plot_options"}
      error_vs_time: {$ref: "#/$defs/plot_options"}
      leidenfrost_sweep: {$ref: "#/$defs/plot_options"}
      oscillation: {$ref: "#/$defs/plot_options"}
