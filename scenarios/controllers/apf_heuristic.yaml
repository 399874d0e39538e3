# The paper's heuristic solution u_g alone (its eq. (18)),
# saturated at u_max: a pure artificial-potential-field controller with the
# paper's gains. Useful as a reference point and for Theorem 2.
type: apf_heuristic
energies:
  - {type: inter_robot, k_a: 12, k_t: 2, r_f: 0.421, k_av: 40}
  - {type: obstacle_repulsion, k_or: 20, r_f: 0.421, k_n: 1.6}
  - {type: obstacle_direction, k_od: 10, k_delta: 0.5, delta: 0.3, k_rho: 2, k_ob: 10}
  - {type: goal_position, k_rp: 5, k_rv_prime: 0.1}
  - {type: goal_velocity, k_rv: 15}
