# Tiny grids for CI: the whole workflow end to end in well under a minute on 2 cores
# (tests/workflow/test_workflow.py). Same structure as config/config.yaml.
model:
  params: {A: 0.8, gamma: 0.03486, l_s: 0.8}
  release: paper

sweeps:
  stability_map:
    grid:
      A: {start: 0.6, stop: 1.2, num: 4}
      omega: {start: 15.0, stop: 60.0, num: 3}
    analysis:
      classify: {n_transient: 100, n_keep: 50}
    curves: {seeds: {continuation: pd_boundary}, max_points: 60}
    shards: 4
  pd_boundary:
    grid: {omega: {values: [30.0, 50.0]}}
    analysis:
      continuation: {param: A, start: 0.7, stop: 1.2, n_steps: 8, tol: 1.0e-3, max_boundaries: 2}
  omega_bif:
    grid: {omega: {start: 20.0, stop: 80.0, num: 5}}
    fixed: {A: 0.8}
    analysis:
      classify: {n_transient: 100, n_keep: 50}
      orbit: {n_maps: 50, n_transient: 100}
      climb: {n: 20, n_transient: 50}
  ls_bif:
    grid: {l_s: {start: 0.8, stop: 1.0, num: 3}}
    analysis:
      orbit: {n_maps: 50, n_transient: 100}
  omega_cases:
    grid: {omega: {values: [15.0, 15.3, 19.0, 25.0, 30.0, 55.0, 60.0, 70.0]}}
    analysis:
      classify: {n_transient: 100, n_keep: 50}
      orbit: {n_maps: 50, n_transient: 100}
      spectrum: {n_leaps: 32, n_transient: 50, f_max: 8.0, n_freq: 257}
      trajectory: {n_leaps: 3, n_transient: 100, dt: 0.05}
    shards: 2
  ls_cases:
    grid: {l_s: {values: [1.0, 0.9, 0.8, 0.73, 0.715, 0.69]}}
    analysis:
      orbit: {n_maps: 50, n_transient: 100}
      spectrum: {n_leaps: 32, n_transient: 50, f_max: 8.0, n_freq: 257}
      trajectory: {n_leaps: 3, n_transient: 100, dt: 0.05}

figures:
  fig2_cycle: {sweeps: {cycle: omega_cases}, options: {value: 25.0}}
  fig3_stability_map: {sweeps: {map: stability_map, boundary: pd_boundary, curves: stability_map}}
  fig4_bifurcation_omega: {sweeps: {bif: omega_bif}}
  fig5_omega_15_30: {sweeps: {cases: omega_cases}, options: {values: [15.0, 30.0]}}
  fig5b_omega_doubling: {sweeps: {cases: omega_cases}, options: {values: [60.0, 70.0]}}
  fig6_omega_55_60: {sweeps: {cases: omega_cases}, options: {values: [55.0, 60.0], closeup: true}}
  fig7_climb_rate: {sweeps: {bif: omega_bif}}
  fig8_bifurcation_ls: {sweeps: {bif: ls_bif}}
  fig9_ls_cases: {sweeps: {cases: ls_cases}, options: {values: [0.9, 0.8, 0.73, 0.715, 0.69], closeup: true}}
  fig9b_ls_doubling: {sweeps: {cases: ls_cases}, options: {values: [1.0, 0.9]}}
  fig12_time_series: {sweeps: {cases: omega_cases}, options: {values: [15.3, 19.0], n_leaps: 2}}

animation:
  enabled: true
  n_leaps: 2
  n_transient: 50
  frames_per_leap: 8
  dpi: 40

reproduction: {readings: default, scales: false, basin: {n_theta: 12, n_theta_dot: 12, blocked_depths: [0.1]}, maps: {A: {num: 3}, omega: {num: 3}}}
