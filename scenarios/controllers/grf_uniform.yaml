# The paper's non-heuristic version: grf_paper with the uniform sampler, i.e.
# without u_g's cone (the paper's k_u = 1: every grid candidate is evaluated),
# all else as grf_paper (no safety filter). With the filter: grf_uniform_filtered.
type: grf_predictive
horizon: 0.15
inference: {tolerance: 1.0e-6, max_iterations: 50}
sampler: {type: uniform, k_theta: 12, k_phi: 12, n_u: 2}
energies:
  - {type: inter_robot, k_a: 12, k_t: 2, r_f: 0.421, k_av: 40}
  - {type: obstacle_repulsion, k_or: 20, r_f: 0.421, k_n: 1.6}
  - {type: obstacle_direction, k_od: 10, k_delta: 0.5, delta: 0.3, k_rho: 2, k_ob: 10}
  - {type: goal_position, k_rp: 5, k_rv_prime: 0.1}
  - {type: goal_velocity, k_rv: 15}
