# The paper's controller with the paper's table, verbatim (Table "Algorithm
# parameters"; H = 0.15 s, k_theta = k_phi = 12, n_u = 2, k_u = 0.2). The open
# readings of the paper keep the options' defaults (docs/deviations.md,
# "Readings"; e.g. the cone also offers the exact u_g direction).
type: grf_predictive
horizon: 0.15
inference: {tolerance: 1.0e-6, max_iterations: 50}
sampler: {type: heuristic_cone, k_theta: 12, k_phi: 12, n_u: 2, k_u: 0.2}
energies:
  - {type: inter_robot, k_a: 12, k_t: 2, r_f: 0.421, k_av: 40}
  - {type: obstacle_repulsion, k_or: 20, r_f: 0.421, k_n: 1.6}
  - {type: obstacle_direction, k_od: 10, k_delta: 0.5, delta: 0.3, k_rho: 2, k_ob: 10}
  - {type: goal_position, k_rp: 5, k_rv_prime: 0.1}
  - {type: goal_velocity, k_rv: 15}
