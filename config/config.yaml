# The science of the DSAC workflow: model defaults, sweeps, figures, animation.
# Schema (every key, its meaning and default): workflow/schemas/config.schema.yaml.
# Every section is described in config/README.md. Cores, memory and executors are in the
# profiles (profiles/<name>/) and the rules' resources, never here.
#
# Parameter values are the paper's (Table I, Figs. 2-12). Where the paper leaves a range
# unstated, the range below is chosen to show the phenomenon in this model and the caption
# (workflow/report/<figure>.rst) says so.

model:
  params: {A: 0.8, gamma: 0.03486, l_s: 0.8, m_s: 0.7, L_s: 1.6666666666666667, J_Ls: 0.00355,
           leg_com: 1.0, J_Bs: 0.0}
  physical: {g: 0.98, d_wall: 0.045}          # footnote 1: omega [rad/s] -> gamma
  reading: {leg: below, body: folded, phase_sign: 1, wall_gap: 1.0}   # docs/MODEL.md's default
  release: paper                               # the paper's eq. (3)
  jacobian: exact                              # multipliers, Lyapunov: exact (forward: the paper's)
  options: {rtol: 1.0e-10, atol: 1.0e-12}

sweeps:
  # Fig. 3: the A-omega stability map (200 x 200; the paper does not state its axis ranges)
  stability_map:
    description: "A-omega stability map: regime, P1 and P2 fixed points and multipliers per cell"
    grid:
      A: {start: 0.05, stop: 1.25, num: 200}
      omega: {start: 5.0, stop: 80.0, num: 200}
    analysis:
      classify: {n_transient: 200, n_keep: 100}
    # Fig. 3's doubling boundary as continued curves over the map's plane, seeded by the
    # per-row boundaries of pd_boundary (a row already on a curve is skipped)
    curves: {kinds: [pd], seeds: {continuation: pd_boundary}}
    shards: 10  # contiguous blocks of A (4,000 cells each): more shards even out the cost that grows with A

  # Fig. 3 overlay: the period-doubling boundary, by continuation in A at fixed omega
  pd_boundary:
    description: "Stability boundaries of the period-1 gait along A, refined by bisection to 1e-4"
    grid: {omega: {start: 10.0, stop: 80.0, num: 36}}
    analysis:
      continuation: {param: A, start: 0.3, stop: 1.5, n_steps: 40, tol: 1.0e-4, max_boundaries: 4}

  # Figs. 4 and 7: omega at A = 0.8 (range chosen to include this model's doubling, ~65 rad/s)
  omega_bif:
    description: "Bifurcation in omega at A = 0.8: forward orbits, climb rates, classification"
    grid: {omega: {start: 10.0, stop: 120.0, num: 221}}
    fixed: {A: 0.8}
    analysis:
      classify: {n_transient: 200, n_keep: 100}
      orbit: {n_maps: 1000, n_transient: 1000}
      climb: {n: 50, n_transient: 200}
    shards: 2

  # Fig. 8: l_s at Table I (range chosen to include the paper's values and this model's doubling)
  ls_bif:
    description: "Bifurcation in l_s at A = 0.8, omega = 25 rad/s"
    grid: {l_s: {start: 0.6, stop: 1.3, num: 211}}
    analysis:
      classify: {n_transient: 200, n_keep: 100}
      orbit: {n_maps: 1000, n_transient: 1000}
      climb: {n: 50, n_transient: 200}
    shards: 2

  # Figs. 2, 5, 6, 12 (and 5b): single drive frequencies at A = 0.8. 25 rad/s is Table I
  # (Fig. 2), 15.3 and 19 the experiment's (Fig. 12), 70 and 100 past this model's doubling,
  # 30 and 35 past the doubling of the preset paper_fit (at 25; Fig. 5b shows each its own).
  omega_cases:
    description: "Single frequencies at A = 0.8: attractor, Poincare points, Welch spectra, motion"
    grid: {omega: {values: [15.0, 15.3, 19.0, 25.0, 30.0, 35.0, 55.0, 60.0, 70.0, 100.0]}}
    analysis:
      classify: {}
      orbit: {n_maps: 2000, n_transient: 1000}
      spectrum: {n_leaps: 256, n_transient: 500, samples_per_drive_period: 64, f_max: 8.0, n_freq: 257}
      trajectory: {n_leaps: 12, n_transient: 1000, dt: 0.01}

  # Fig. 9 (and 9b): link ratios; the paper's five plus 1.0 and 1.2 past this model's doubling
  ls_cases:
    description: "Single link ratios l_s at Table I: attractor, Poincare points, Welch spectra"
    grid: {l_s: {values: [1.2, 1.0, 0.9, 0.8, 0.73, 0.715, 0.69]}}
    analysis:
      classify: {}
      orbit: {n_maps: 2000, n_transient: 1000}
      spectrum: {n_leaps: 256, n_transient: 500, samples_per_drive_period: 64, f_max: 8.0, n_freq: 257}
      trajectory: {n_leaps: 12, n_transient: 1000, dt: 0.01}

figures:
  fig2_cycle:
    sweeps: {cycle: omega_cases}
    options: {value: 25.0}
  fig3_stability_map:
    sweeps: {map: stability_map, boundary: pd_boundary, curves: stability_map}
  fig4_bifurcation_omega:
    sweeps: {bif: omega_bif}
  fig5_omega_15_30:
    sweeps: {cases: omega_cases}
    options: {values: [15.0, 30.0]}
  fig5b_omega_doubling:          # the cells around the sweep's own first doubling
    sweeps: {cases: omega_cases}
  fig6_omega_55_60:
    sweeps: {cases: omega_cases}
    options: {values: [55.0, 60.0], closeup: true}
  fig7_climb_rate:
    sweeps: {bif: omega_bif}
  fig8_bifurcation_ls:
    sweeps: {bif: ls_bif}
  fig9_ls_cases:
    sweeps: {cases: ls_cases}
    options: {values: [0.9, 0.8, 0.73, 0.715, 0.69], closeup: true}
  fig9b_ls_doubling:
    sweeps: {cases: ls_cases}
    options: {values: [1.2, 1.0, 0.9]}
  fig12_time_series:
    sweeps: {cases: omega_cases}
    options: {values: [15.3, 19.0], n_leaps: 8}

animation:
  enabled: true
  filename: climb.gif
  fixed: {}            # Table I
  n_leaps: 6
  fps: 20
  frames_per_leap: 16
  dpi: 90

# The reproduction study (docs/REPRODUCTION.md; target `readings`): every claim of the paper
# checked under every model reading, the basin of attraction of the Table I gait, the friction
# the stable gaits need, and where release "contact" changes Fig. 3's verdict.
reproduction:
  shards: 2
  readings: all          # all | default
  scales: true           # also the gamma / A rescalings tried as reconciliations
  lifted: false          # also blocked_depth = inf setups
  blocked_depth: 0.1
  search: true           # the search for the paper's model (docs/REPRODUCTION.md §6)
  neimark_sacker: true   # the Neimark-Sacker scan of P1 and P2, and the 1:2 resonance table
  preset_figures: true   # the figures below also under preset paper_fit: results/figures/paper_fit/
  basin: {theta: [-1.0, 0.2], theta_dot: [-0.2, 1.1], n_theta: 120, n_theta_dot: 120, n_max: 200, chunk: 10, radius: 0.05, blocked_depths: [0.1, .inf]}
  maps:
    A: {start: 0.05, stop: 1.25, num: 25}
    omega: {start: 5.0, stop: 80.0, num: 25}
