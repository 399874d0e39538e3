# The paper's real-experiment parameter set (Tello drones): H = 0.06 s, r_f = 0.7033 m,
# k_u = 0.3, k_n = 1.2, k_a = 24, k_rp = 28; other gains as the first column of its table.
type: grf_predictive
horizon: 0.06
inference: {tolerance: 1.0e-6, max_iterations: 50}
sampler: {type: heuristic_cone, k_theta: 12, k_phi: 12, n_u: 2, k_u: 0.3}
energies:
  - {type: inter_robot, k_a: 24, k_t: 2, r_f: 0.7033, k_av: 40}
  - {type: obstacle_repulsion, k_or: 20, r_f: 0.7033, k_n: 1.2}
  - {type: obstacle_direction, k_od: 10, k_delta: 0.5, delta: 0.3, k_rho: 2, k_ob: 10}
  - {type: goal_position, k_rp: 28, k_rv_prime: 0.1}
  - {type: goal_velocity, k_rv: 15}
