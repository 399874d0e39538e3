# open_space — one group, no obstacles, a constant-velocity reference: the
# setting of the paper's Theorem 2 (velocities converge to v_r) and of its
# steady-state nearest-neighbour distance (paper: 0.412 m for r_f = 0.421 m).
name: open_space
seed: 1
time: {dt: 0.05, duration: 100.0}
robot: {radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}
arena: {min: [0, -5, 0], max: [40, 5, 4]}
obstacles: []
groups:
  - name: flock
    count: 4
    start: [2, 0, 2]
    spacing: 0.421
    jitter: 0.05
    goal: [27, 0, 2]
    reference:
      type: waypoints
      speed: 0.25
      points: [[2, 0, 2], [38, 0, 2]]
    controller: grf_heuristic
