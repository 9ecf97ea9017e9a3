# A study of one's own, over two axes the paper does not sweep: the drive amplitude A against
# the link ratio l_s, and the mass ratio m_s alone. Only what differs from the defaults is
# here (Table I, the default reading, release eq. 3 come from the schema); no figures section,
# so each sweep gets the generic figure that fits it. Run it (README, "Your own study"):
#
#   dsac study config/examples/arm_and_mass.yaml --out runs/arm_and_mass --cores 2

sweeps:
  # 2 axes + classify -> a regime map over (l_s, A)
  arm_map:
    description: "Regimes over the drive amplitude A and the link ratio l_s (omega = 25 rad/s)"
    grid:
      A: {start: 0.2, stop: 1.2, num: 20}
      l_s: {start: 0.6, stop: 1.2, num: 20}
    analysis:
      classify: {n_transient: 60, n_keep: 40}
    shards: 2

  # continuation in A at fixed l_s: the period-doubling line drawn over the regime map
  arm_boundary:
    description: "Where the period-1 gait loses stability along A, per l_s"
    grid: {l_s: {start: 0.6, stop: 1.2, num: 7}}
    analysis:
      continuation: {param: A, start: 0.3, stop: 1.2, n_steps: 12, tol: 1.0e-3, max_boundaries: 2}

  # 1 axis + orbit + climb -> a bifurcation diagram and a climb rate over m_s (at l_s = 1,
  # where the gait doubles near m_s = 0.62)
  mass_line:
    description: "Forward orbits and climb over the mass ratio m_s at l_s = 1"
    grid: {m_s: {start: 0.3, stop: 0.75, num: 31}}
    fixed: {l_s: 1.0}
    analysis:
      orbit: {n_maps: 100, n_transient: 200}
      climb: {n: 50, n_transient: 200}
