# grf_paper with the paper's gains for n = 8 robots per group (scalability
# experiment): k_a = 18, k_n = 1.7, k_or = 18, k_od = 12, k_rp = 26, k_rv = 20,
# k_ob = 18. Everything else as grf_paper (no safety filter): grf_heuristic_n8
# without the filter.
type: grf_predictive
horizon: 0.15
inference: {tolerance: 1.0e-6, max_iterations: 50}
sampler: {type: heuristic_cone, k_theta: 12, k_phi: 12, n_u: 2, k_u: 0.2}
energies:
  - {type: inter_robot, k_a: 18, k_t: 2, r_f: 0.421, k_av: 40}
  - {type: obstacle_repulsion, k_or: 18, r_f: 0.421, k_n: 1.7}
  - {type: obstacle_direction, k_od: 12, k_delta: 0.5, delta: 0.3, k_rho: 2, k_ob: 18}
  - {type: goal_position, k_rp: 26, k_rv_prime: 0.1}
  - {type: goal_velocity, k_rv: 20}
