# grf_uniform with grf_heuristic's safety_filter: the uniform sampler (every
# grid candidate) with the hard safety filter on robot i's candidates (with
# this sampler the uniform fallback re-filters the same full grid). Not the
# paper's non-heuristic version (that is grf_uniform); it pairs with
# grf_heuristic as grf_uniform pairs with grf_paper.
type: grf_predictive
horizon: 0.15
inference: {tolerance: 1.0e-6, max_iterations: 50}
safety_filter: {enabled: true, horizon: 0.5, margin: 0.03, fallback: uniform}
sampler: {type: uniform, k_theta: 12, k_phi: 12, n_u: 2}
energies:
  - {type: inter_robot, k_a: 12, k_t: 2, r_f: 0.421, k_av: 40}
  - {type: obstacle_repulsion, k_or: 20, r_f: 0.421, k_n: 1.6}
  - {type: obstacle_direction, k_od: 10, k_delta: 0.5, delta: 0.3, k_rho: 2, k_ob: 10}
  - {type: goal_position, k_rp: 5, k_rv_prime: 0.1}
  - {type: goal_velocity, k_rv: 15}
