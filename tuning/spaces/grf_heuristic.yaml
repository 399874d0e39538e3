# The gains of the GRF heuristic predictive controller (preset grf_heuristic;
# the paper's table is the start point). Distances (r_f), the sampler's grid and
# the inference settings stay fixed: they are the design, not gains.
preset: grf_heuristic
parameters:
  - {path: groups.*.controller.energies.inter_robot.k_a, lower: 2, upper: 60, scale: log}
  - {path: groups.*.controller.energies.inter_robot.k_av, lower: 5, upper: 200, scale: log}
  - {path: groups.*.controller.energies.obstacle_repulsion.k_or, lower: 4, upper: 100, scale: log}
  - {path: groups.*.controller.energies.obstacle_direction.k_od, lower: 2, upper: 50, scale: log}
  - {path: groups.*.controller.energies.obstacle_direction.k_ob, lower: 2, upper: 50, scale: log}
  - {path: groups.*.controller.energies.goal_position.k_rp, lower: 1, upper: 25, scale: log}
  - {path: groups.*.controller.energies.goal_position.k_rv_prime, lower: 0.02, upper: 0.5, scale: log}
  - {path: groups.*.controller.energies.goal_velocity.k_rv, lower: 3, upper: 75, scale: log}
  - {path: groups.*.controller.sampler.k_u, lower: 0.05, upper: 0.5}
