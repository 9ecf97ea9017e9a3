$schema: "https://json-schema.org/draft/2020-12/schema"
title: DSAC workflow configuration
description: >-
  The science of the workflow: the model defaults, the parameter sweeps, the figures, the
  animation and the reproduction study (config/README.md describes every section). Cores,
  memory and executors live in the profiles (profiles/<name>/) and the rules' resources,
  never here.
  Every key has a description and a default; in a sweep, a null override means "inherit from
  the model section". dsac.study.check_config validates a config against this schema, fills the
  defaults and checks parameter ranges against the one table in dsac/params.py.
type: object
additionalProperties: false
default: {}

$defs:
  # -- model parameters -------------------------------------------------------------------
  params_override:
    description: >-
      Model parameters (nondimensional, Table I), each null to inherit. omega (rad/s) sets
      gamma = g/(d_wall omega^2) with the physical set's g and d_wall; give omega or gamma.
    type: object
    additionalProperties: false
    default: {}
    properties:
      A: {description: "amplitude of phi(tau) = A sin(tau) [rad]", type: ["number", "null"], default: null}
      omega: {description: "drive frequency [rad/s]; sets gamma", type: ["number", "null"], default: null}
      gamma: {description: "nondimensional gravity g/(d_wall omega^2)", type: ["number", "null"], default: null}
      l_s: {description: "link length ratio l/L", type: ["number", "null"], default: null}
      m_s: {description: "mass ratio m/(m+M)", type: ["number", "null"], default: null}
      L_s: {description: "leg length over the wall unit L/d_wall", type: ["number", "null"], default: null}
      J_Ls: {description: "leg inertia about the leg's centre of mass J_L/(L^2 (m+M))", type: ["number", "null"], default: null}
      leg_com: {description: "leg's centre of mass as a fraction of L from the tip (1: at the joint)", type: ["number", "null"], default: null}
      J_Bs: {description: "body inertia about the body mass J_B/(L^2 (m+M))", type: ["number", "null"], default: null}

  reading_override:
    description: Model reading (docs/MODEL.md §2), each key null to inherit.
    type: object
    additionalProperties: false
    default: {}
    properties:
      leg: {description: "leg hangs below its tip or stands above it", enum: ["below", "above", null], default: null}
      body: {description: "body folded back toward the tip or straight", enum: ["folded", "straight", null], default: null}
      phase_sign: {description: "sign s of phi in the body angle", enum: [1, -1, null], default: null}
      wall_gap: {description: "distance between the walls in d_wall (docs/MODEL.md: 1; the paper's text: 2)", type: ["number", "null"], default: null}

  options_override:
    description: Solver tolerances and limits (dsac.params.OPTION_PARAMS), each null to inherit.
    type: object
    additionalProperties: false
    default: {}
    properties:
      rtol: {description: "relative tolerance of the stance integrator", type: ["number", "null"], default: null}
      atol: {description: "absolute tolerance of the stance integrator", type: ["number", "null"], default: null}
      flight_limit: {description: "longest flight before status no_wall [tau]", type: ["number", "null"], default: null}
      stance_limit: {description: "longest stance before status fall [tau]", type: ["number", "null"], default: null}
      flight_grid: {description: "step of the grid that brackets the wall hit [tau]", type: ["number", "null"], default: null}
      max_step: {description: "largest stance step [tau]", type: ["number", "null"], default: null}
      blocked_depth: {description: "how far the tip may move into the wall it leaves before the leap is blocked [d_wall]; .inf: never", type: ["number", "null"], default: null}
      strict:
        description: flags that end a leap (status flagged)
        type: ["array", "null"]
        items: {enum: ["tension_landing", "tension_stance", "body_crosses_wall", "joint_crosses_wall", "tip_into_wall"]}
        default: null

  axis:
    description: >-
      One grid axis: either an explicit strictly monotonic list (values) or start, stop and num
      points (numpy.linspace, both ends included).
    x-allowed: "{values: [v1, v2, ...]} or {start: a, stop: b, num: n}"
    type: ["object", "null"]
    additionalProperties: false
    default: null
    properties:
      values: {description: "explicit coordinate values (strictly monotonic)", type: ["array", "null"], items: {type: number}, minItems: 1, default: null}
      start: {description: "first value", type: ["number", "null"], default: null}
      stop: {description: "last value (included)", type: ["number", "null"], default: null}
      num: {description: "number of values (at most 1000000; the data of a shard and a sweep are bounded too)", type: ["integer", "null"], minimum: 1, maximum: 1000000, default: null}
    anyOf:
      - {type: "null"}
      - {type: object, required: ["values"], properties: {values: {type: array}}}
      - {type: object, required: ["start", "stop", "num"], properties: {start: {type: number}, stop: {type: number}, num: {type: integer}}}

  # -- analyses per cell ------------------------------------------------------------------
  # Counts have generous maxima (far above any use): an extra zero or three is a config error,
  # not a MemoryError in every cell or a job that runs for days. dsac.study.check_config also
  # bounds the result data of one shard (512 MiB) and of one merged sweep (4 GiB).
  classify:
    description: >-
      dsac.analysis.classify per cell: period-1 fixed point (Newton), its multipliers, the
      period-2 orbit, forward iteration, period and Lyapunov exponent -> regime. true: defaults.
    type: ["object", "boolean", "null"]
    additionalProperties: false
    default: null
    properties:
      n_transient: {description: "leaps dropped before the attractor is examined", type: integer, minimum: 0, maximum: 1000000, default: 300}
      n_keep: {description: "leaps examined for the period and the Lyapunov exponent", type: integer, minimum: 2, maximum: 100000, default: 200}
      max_period: {description: "longest period looked for", type: integer, minimum: 1, maximum: 1000, default: 64}
  orbit:
    description: "dsac.analysis.orbit per cell: forward iteration, n_maps Poincare points kept. true: defaults."
    type: ["object", "boolean", "null"]
    additionalProperties: false
    default: null
    properties:
      n_maps: {description: "maps (leaps) kept", type: integer, minimum: 1, maximum: 1000000, default: 2000}
      n_transient: {description: "maps dropped first", type: integer, minimum: 0, maximum: 1000000, default: 500}
  climb:
    description: "dsac.analysis.climb_rate per cell: mean climb over n leaps (the paper's N ~ 50). true: defaults."
    type: ["object", "boolean", "null"]
    additionalProperties: false
    default: null
    properties:
      n: {description: "leaps averaged", type: integer, minimum: 1, maximum: 1000000, default: 50}
      n_transient: {description: "leaps dropped first", type: integer, minimum: 0, maximum: 1000000, default: 200}
  spectrum:
    description: "dsac.analysis.power_spectrum per cell: Welch (Hamming) PSD of theta(tau) on the attractor. true: defaults."
    type: ["object", "boolean", "null"]
    additionalProperties: false
    default: null
    properties:
      n_leaps: {description: "leaps of the sampled attractor", type: integer, minimum: 2, maximum: 100000, default: 200}
      n_transient: {description: "leaps dropped first", type: integer, minimum: 0, maximum: 1000000, default: 200}
      samples_per_drive_period: {description: "uniform samples per drive period 2 pi / omega (at least 8: the Nyquist frequency, half of it, lies above the leap frequency 2, and the fewest leaps give 8 samples)", type: integer, minimum: 8, maximum: 4096, default: 64}
      n_freq: {description: "points of the stored frequency axis 0..f_max (257 with f_max 8 keeps Welch's native 1/32 bins)", type: integer, minimum: 2, maximum: 1000000, default: 257}
      f_max: {description: "largest stored frequency, in units of the drive frequency (the leap frequency is 2); at most the Nyquist frequency samples_per_drive_period / 2 (checked by dsac.study.check_config: above it the stored spectrum would be NaN)", type: number, exclusiveMinimum: 0, default: 8.0}
      n_peaks: {description: "strongest spectral peaks found and stored", type: integer, minimum: 1, maximum: 1000, default: 5}
  trajectory:
    description: "Model.trajectory per cell: the motion on the attractor sampled uniformly in time. true: defaults."
    type: ["object", "boolean", "null"]
    additionalProperties: false
    default: null
    properties:
      n_leaps: {description: "leaps sampled", type: integer, minimum: 1, maximum: 10000, default: 1}
      n_transient: {description: "leaps dropped first (from the default start) to reach the attractor", type: integer, minimum: 0, maximum: 1000000, default: 300}
      dt: {description: "sampling step in tau = omega t (at least 1e-4)", type: number, minimum: 1.0e-4, default: 0.01}
  continuation:
    description: >-
      dsac.analysis.continuation per cell: follow the period-k orbit along one parameter (not on
      the grid) and record where it changes stability (bisection to tol). true: defaults.
    type: ["object", "boolean", "null"]
    additionalProperties: false
    default: null
    properties:
      param: {description: "parameter followed", enum: ["A", "omega", "gamma", "l_s", "m_s", "L_s", "J_Ls", "leg_com", "J_Bs"], default: "omega"}
      start: {description: "first value of the parameter", type: number, default: 5.0}
      stop: {description: "last value of the parameter", type: number, default: 60.0}
      n_steps: {description: "continuation steps between start and stop", type: integer, minimum: 1, maximum: 100000, default: 50}
      tol: {description: "bisection tolerance on the parameter; at least 1e-12 x max(1, |start|, |stop|) (checked by dsac.study.check_config): below that the bisection cannot shrink the bracket meaningfully", type: number, minimum: 1.0e-12, default: 0.0001}
      period: {description: "period k of the followed orbit", type: integer, minimum: 1, maximum: 1000, default: 1}
      max_boundaries: {description: "boundaries stored per cell", type: integer, minimum: 1, maximum: 1000, default: 4}

  # -- the curves of a sweep's plane (not per cell: one job per sweep) -------------------
  curves:
    description: >-
      dsac.analysis.continue_curve for a sweep over two parameters: codimension-1 curves of
      the period-k point, continued from seeds (explicit points and the boundary points of a
      continuation sweep over the same plane) into results/sweeps/<name>.curves.nc (rule
      sweep_curves; dsac.study.curves). It needs seeds: from points, or a continuation sweep.
    type: ["object", "null"]
    additionalProperties: false
    default: null
    properties:
      kinds: {description: "curve kinds, each continued from every seed: pd (a multiplier -1), ns (a complex pair on the unit circle), fold (a multiplier +1)", type: array, items: {enum: ["pd", "ns", "fold"]}, minItems: 1, uniqueItems: true, default: ["pd"]}
      period: {description: "period k of the fixed point of P^k followed", type: integer, minimum: 1, maximum: 1000, default: 1}
      params: {description: "the two parameters of the curves' plane (null: the sweep's two grid axes)", type: ["array", "null"], items: {enum: ["A", "omega", "gamma", "l_s", "m_s", "L_s", "J_Ls", "leg_com", "J_Bs"]}, minItems: 2, maxItems: 2, default: null}
      seeds:
        description: Where the curves start; a seed already on a computed curve of its kind is skipped.
        type: object
        additionalProperties: false
        default: {}
        properties:
          from: {description: "explicit seeds, each a mapping of both parameters to values near the curve", type: array, items: {type: object, additionalProperties: {type: number}}, default: []}
          continuation: {description: "a sweep with a continuation analysis over the same plane: its boundary points of each kind, row by row, seed the curves after the from points (null: none)", type: ["string", "null"], default: null}
      bounds:
        description: "parameter -> [low, high]: where a curve stops (status at its bound); a parameter left out is bounded by its grid range, or by its own range when it is not on the grid"
        type: object
        additionalProperties: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        default: {}
      max_points: {description: "points at most per curve", type: integer, minimum: 2, maximum: 100000, default: 200}
      step: {description: "first pseudo-arclength step in the scaled variables (each parameter over its seed value)", type: number, exclusiveMinimum: 0.0, maximum: 1.0, default: 0.02}
      tol: {description: "the corrector's tolerance on its scaled step", type: number, exclusiveMinimum: 0.0, maximum: 1.0e-3, default: 1.0e-9}
      stop_on_flags: {description: "a curve ends where the flags that judge its gait's admissibility (tension, friction) change (status flag_changed); false: it continues through them", type: boolean, default: true}
      on_curve: {description: "a seed this close to a computed curve of its kind is skipped, as a fraction of the plane (each parameter scaled by the span of its bounds)", type: number, exclusiveMinimum: 0.0, maximum: 1.0, default: 0.01}

properties:
  preset:
    description: >-
      A named fit of the reproduction study (dsac.reproduction.PRESETS, docs/REPRODUCTION.md
      §7), or null: every sweep then runs the preset's model at the paper's values (omega
      through the preset's omega scale, gamma / scale^2, its leg_com, J_Bs and l_s mode).
    type: ["string", "null"]
    default: null
  model:
    description: >-
      Defaults for every sweep: Table I parameters, docs/MODEL.md's default reading, the release
      rule, the solver options and the physical g, d_wall that convert omega to gamma.
    type: object
    additionalProperties: false
    default: {}
    properties:
      params:
        description: Model parameters (nondimensional, Table I).
        type: object
        additionalProperties: false
        default: {}
        properties:
          A: {description: "amplitude of phi(tau) = A sin(tau) [rad]", type: number, default: 0.8}
          gamma: {description: "nondimensional gravity g/(d_wall omega^2) (Table I: omega = 25 rad/s)", type: number, default: 0.03486}
          omega: {description: "drive frequency [rad/s]; when given it sets gamma and overrides it", type: ["number", "null"], default: null}
          l_s: {description: "link length ratio l/L", type: number, default: 0.8}
          m_s: {description: "mass ratio m/(m+M)", type: number, default: 0.7}
          L_s: {description: "leg length over the wall unit L/d_wall", type: number, default: 1.6666666666666667}
          J_Ls: {description: "leg inertia about the leg's centre of mass J_L/(L^2 (m+M))", type: number, default: 0.00355}
          leg_com: {description: "leg's centre of mass as a fraction of L from the tip (1: at the joint)", type: number, default: 1.0}
          J_Bs: {description: "body inertia about the body mass J_B/(L^2 (m+M))", type: number, default: 0.0}
      physical:
        description: The physical g and d_wall (footnote 1) that convert omega [rad/s] to gamma and climbs to m/s.
        type: object
        additionalProperties: false
        default: {}
        properties:
          g: {description: "effective gravitational acceleration [m/s2] (a tenth of g on the inclined air table)", type: number, default: 0.98}
          d_wall: {description: "length unit d_wall [m]", type: number, default: 0.045}
      reading:
        description: Model reading (docs/MODEL.md §2).
        type: object
        additionalProperties: false
        default: {}
        properties:
          leg: {description: "leg hangs below its tip or stands above it", enum: ["below", "above"], default: "below"}
          body: {description: "body folded back toward the tip or straight", enum: ["folded", "straight"], default: "folded"}
          phase_sign: {description: "sign s of phi in the body angle", enum: [1, -1], default: 1}
          wall_gap: {description: "distance between the walls in d_wall (docs/MODEL.md: 1; the paper's text: 2)", type: number, default: 1.0}
      release:
        description: "release rule: paper (tau = 0 mod 2 pi, eq. 3, a 2-D map) or contact (lambda_n = 0, eq. 2, a 3-D map)"
        enum: ["paper", "contact"]
        default: "paper"
      jacobian:
        description: "how Newton's Jacobians, the multipliers and the Lyapunov exponents are formed: exact (the derivative of the map the kernels compute), forward (finite differences, the paper's method) or central"
        enum: ["exact", "forward", "central"]
        default: "exact"
      options:
        description: Solver tolerances and limits (dsac.params.OPTION_PARAMS).
        type: object
        additionalProperties: false
        default: {}
        properties:
          rtol: {description: "relative tolerance of the stance integrator", type: number, default: 1.0e-10}
          atol: {description: "absolute tolerance of the stance integrator", type: number, default: 1.0e-12}
          flight_limit: {description: "longest flight before status no_wall [tau]", type: number, default: 12.566370614359172}
          stance_limit: {description: "longest stance before status fall [tau]", type: number, default: 12.566370614359172}
          flight_grid: {description: "step of the grid that brackets the wall hit [tau]", type: number, default: 0.05}
          max_step: {description: "largest stance step [tau] (also the spacing of the lambda_n samples)", type: number, default: 0.1}
          blocked_depth: {description: "how far the tip may move into the wall it leaves before the leap is blocked [d_wall]; .inf: never", type: number, default: 0.1}
          strict:
            description: flags that end a leap (status flagged)
            type: array
            items: {enum: ["tension_landing", "tension_stance", "body_crosses_wall", "joint_crosses_wall", "tip_into_wall"]}
            default: []

  sweeps:
    description: >-
      Named parameter sweeps; each becomes results/sweeps/<name>.nc, computed in shards
      results/sweeps/<name>/shard~<i>.nc. Names are lower-case identifiers.
    type: object
    default: {}
    additionalProperties: false
    patternProperties:
      "^[a-z][a-z0-9_]*$":
        description: One sweep.
        type: object
        additionalProperties: false
        required: ["grid", "analysis"]
        properties:
          description: {description: "what the sweep is for (goes into the NetCDF summary)", type: string, default: ""}
          grid:
            description: >-
              The swept parameters in order; the first is the outer dimension that shards split.
              Any of A, omega or gamma, l_s, m_s, L_s, J_Ls, leg_com, J_Bs.
            type: object
            minProperties: 1
            additionalProperties: false
            default: {}
            properties:
              A: {$ref: "#/$defs/axis", description: "grid over A [rad]", default: null}
              omega: {$ref: "#/$defs/axis", description: "grid over omega [rad/s] (gamma follows)", default: null}
              gamma: {$ref: "#/$defs/axis", description: "grid over gamma", default: null}
              l_s: {$ref: "#/$defs/axis", description: "grid over l_s", default: null}
              m_s: {$ref: "#/$defs/axis", description: "grid over m_s", default: null}
              L_s: {$ref: "#/$defs/axis", description: "grid over L_s", default: null}
              J_Ls: {$ref: "#/$defs/axis", description: "grid over J_Ls", default: null}
              leg_com: {$ref: "#/$defs/axis", description: "grid over leg_com", default: null}
              J_Bs: {$ref: "#/$defs/axis", description: "grid over J_Bs", default: null}
          fixed: {$ref: "#/$defs/params_override", description: "parameters held fixed (override model.params)", default: {}}
          reading: {$ref: "#/$defs/reading_override", description: "model reading overrides", default: {}}
          release: {description: "release rule override (null: model.release)", enum: ["paper", "contact", null], default: null}
          jacobian: {description: "Jacobian override (null: model.jacobian): exact, forward or central", enum: ["exact", "forward", "central", null], default: null}
          options: {$ref: "#/$defs/options_override", description: "solver option overrides", default: {}}
          analysis:
            description: The analyses run in every cell (at least one).
            type: object
            additionalProperties: false
            default: {}
            properties:
              classify: {$ref: "#/$defs/classify", description: "classification with fixed points P1/P2", default: null}
              orbit: {$ref: "#/$defs/orbit", description: "forward orbit of n_maps maps", default: null}
              climb: {$ref: "#/$defs/climb", description: "average climb rate", default: null}
              spectrum: {$ref: "#/$defs/spectrum", description: "Welch power spectrum", default: null}
              trajectory: {$ref: "#/$defs/trajectory", description: "sampled motion on the attractor", default: null}
              continuation: {$ref: "#/$defs/continuation", description: "stability boundaries along one parameter", default: null}
          curves: {$ref: "#/$defs/curves", description: "bifurcation curves of the sweep's plane (one job per sweep, results/sweeps/<name>.curves.nc)", default: null}
          shards:
            description: >-
              Number of shards (jobs) the outer dimension is split into; at most its number of
              values. Does not change any number in the merged dataset.
            type: integer
            minimum: 1
            default: 1
          on_cell_error:
            description: >-
              What a Python exception inside a cell (a software fault, not a physical outcome)
              does: fail (its shard job fails with one line naming the cell and the exception,
              nothing of it is merged, the next run computes it again) or record (the cell gets
              status exception and fill values; the merged file's cell_faults and
              cell_fault_reasons say how many cells raised and why, and dsac study prints them).
            enum: ["fail", "record"]
            default: "fail"

  figures:
    description: >-
      Figures to draw into results/figures/<id>.png and .pdf; each names a registered function
      of dsac.plots.paper.FIGURES and the sweeps it reads. The caption is workflow/report/<id>.rst.
    type: object
    default: {}
    additionalProperties: false
    patternProperties:
      "^[a-z][a-z0-9_]*$":
        description: One figure.
        type: object
        additionalProperties: false
        properties:
          plot: {description: "name of the figure function in dsac.plots.paper.FIGURES (null: the figure id)", type: ["string", "null"], default: null}
          sweeps:
            description: "role -> sweep name: the datasets the figure function receives"
            type: object
            additionalProperties: {type: string}
            default: {}
          options:
            description: "keyword arguments of the figure function (values shown, close-up boxes, ...)"
            type: object
            default: {}

  reproduction:
    description: >-
      The reproduction study (docs/REPRODUCTION.md; workflow/rules/readings.smk, target
      `readings`): every claim of the paper checked per model reading and scale, the basin of
      attraction of the Table I gait, and the friction / contact maps over Fig. 3's plane. The
      defaults are those of dsac.reproduction.WORKFLOW_DEFAULTS (a test checks they agree).
      dsac.reproduction.workflow_config checks the section once more and refuses an unknown key
      here and a readings value other than all or default, with messages that name the allowed
      values.
    type: object
    default: {}
    properties:
      shards: {description: "jobs the setups (readings x scales) are split into", type: integer, minimum: 1, maximum: 1000, default: 2}
      readings: {description: "all: the 16 readings of docs/MODEL.md §2 with release paper, then the default reading with release contact; default: the default reading only", type: string, default: "all"}
      scales: {description: "also the rescalings of the paper's (A, omega) onto the model's tried as reconciliations (A x fit, gamma/2, gamma/4, ...)", type: boolean, default: true}
      lifted: {description: "also the default reading and release contact with blocked_depth = .inf (the failure criterion of docs/MODEL.md §7 lifted)", type: boolean, default: false}
      blocked_depth: {description: "blocked_depth of every setup but the lifted ones (docs/MODEL.md §7) [d_wall]", type: number, default: 0.1}
      search: {description: "also the search for the paper's model (docs/REPRODUCTION.md §6): the claims over the leg's mass position x body inertia x omega scale x l_s mode, releases paper and contact, and every preset's setup (results/reproduction/search.csv)", type: boolean, default: false}
      neimark_sacker: {description: "also the Neimark-Sacker scan: continuation of P1 and P2 along A, omega, l_s, leg_com, J_Bs (results/reproduction/neimark_sacker.csv), the 1:2 resonance table (results/reproduction/resonance_1to2.csv) and the 1:2 point from the P1's curves (results/reproduction/resonance_curves.csv)", type: boolean, default: false}
      preset_figures: {description: "also the paper's figures (the figures section) under every preset of dsac.reproduction.PRESETS, into results/figures/<preset>/ (workflow/rules/preset.smk)", type: boolean, default: false}
      basin:
        description: >-
          Basin of attraction of the Table I gait (results/reproduction/basin.nc and
          reproduction_basin.png): every initial state of a theta x theta_dot grid iterated until
          it converges to the gait or n_max leaps pass; one panel per blocked_depth.
        type: object
        additionalProperties: false
        default: {}
        properties:
          theta: {description: "[first, last] theta of the grid of initial states [rad]", type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [-1.0, 0.2]}
          theta_dot: {description: "[first, last] theta_dot = d theta / d tau of the grid", type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [-0.2, 1.1]}
          n_theta: {description: "grid points along theta", type: integer, minimum: 1, maximum: 10000, default: 120}
          n_theta_dot: {description: "grid points along theta_dot", type: integer, minimum: 1, maximum: 10000, default: 120}
          n_max: {description: "leaps at most per initial state", type: integer, minimum: 1, maximum: 100000, default: 200}
          chunk: {description: "leaps per Model.iterate call between two convergence checks", type: integer, minimum: 1, maximum: 100000, default: 10}
          radius: {description: "converged: this close to the gait, measured in its eigenbasis", type: number, exclusiveMinimum: 0.0, default: 0.05}
          blocked_depths: {description: "one panel per value [d_wall]; .inf: never blocked", type: array, items: {type: number}, minItems: 1, default: [0.1, .inf]}
      maps:
        description: >-
          The A-omega grid of the friction-demand and contact-release maps
          (results/reproduction/maps.nc, reproduction_friction_map.png,
          reproduction_contact_map.png): Fig. 3's ranges (sweeps.stability_map), coarser.
        type: object
        additionalProperties: false
        default: {}
        properties:
          A:
            description: "axis over A [rad]: start, stop and num points (numpy.linspace, both ends included)"
            type: object
            additionalProperties: false
            default: {}
            properties:
              start: {description: "first value [rad]", type: number, default: 0.05}
              stop: {description: "last value (included) [rad]", type: number, default: 1.25}
              num: {description: "number of values", type: integer, minimum: 1, maximum: 1000, default: 25}
          omega:
            description: "axis over omega [rad/s]: start, stop and num points (numpy.linspace, both ends included)"
            type: object
            additionalProperties: false
            default: {}
            properties:
              start: {description: "first value [rad/s]", type: number, default: 5.0}
              stop: {description: "last value (included) [rad/s]", type: number, default: 80.0}
              num: {description: "number of values", type: integer, minimum: 1, maximum: 1000, default: 25}

  animation:
    description: The GIF of the robot climbing between the walls (results/figures/<filename>).
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled: {description: "make the animation", type: boolean, default: true}
      filename: {description: "file name under results/figures/", type: string, pattern: "^[A-Za-z0-9_.-]+\\.gif$", default: "climb.gif"}
      fixed: {$ref: "#/$defs/params_override", description: "parameters (default: model.params, i.e. Table I)", default: {}}
      n_leaps: {description: "leaps shown", type: integer, minimum: 1, maximum: 1000, default: 6}
      n_transient: {description: "leaps dropped first to reach the gait", type: integer, minimum: 0, maximum: 1000000, default: 300}
      fps: {description: "frames per second of the GIF", type: integer, minimum: 1, maximum: 60, default: 20}
      frames_per_leap: {description: "frames per leap (the time step follows)", type: integer, minimum: 2, maximum: 1000, default: 24}
      dpi: {description: "resolution of the frames", type: integer, minimum: 20, maximum: 1000, default: 80}
