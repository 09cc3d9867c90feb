# A tiny Monte-Carlo sweep (CEA only, fast) for the report tests: the inner wheel with
# tread + flange-back contact at gauge 1447 mm, random friction and tread position.
name: montecarlo-smoke
description: tiny Monte-Carlo sweep, CEA only
vehicle: {speed_kmh: 10}
track: {gauge_mm: 1447, curve_radius_m: 17.5}
wheel: {side: inner}
contact:
  n_points: 2
  I:
    hertz: {semi_axes: {a_mm: 4.1, b_mm: 3.2, at_load_kN: 25.9}}
  II:
    hertz:
      radii: {wheel_rolling_radius_mm: 352, wheel_transverse_radius_mm: .inf, rail_transverse_radius_mm: 13}
friction: {law: polach, mu0: 0.45}
creep_force: {law: polach}
steady_state:
  table: ../../configs/steady_states_tramcar.csv
  missing_mu0: nearest
analysis:
  time_domain: {enabled: false}
sweep:
  mode: random
  n: 24
  seed: 3
  sampler: lhs
  axes:
    friction.mu0: {distribution: uniform, low: 0.1, high: 0.6}
    contact.I.lateral_position_mm: {distribution: uniform, low: -5, high: 25}
