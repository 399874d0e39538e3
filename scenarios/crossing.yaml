# crossing — four groups of 8 robots cross one point from four sides at the
# same time: every group meets three others in the middle, at the same
# altitude, with no obstacle. References of 12 m at 0.25 m/s; they all pass
# (0, 0, 1.2) at t = 24 s. Gains: the paper's for n = 8 (grf_heuristic_n8).
name: crossing
seed: 1
time: {dt: 0.05, duration: 70.0}
robot: {radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}
arena: {min: [-9, -9, 0], max: [9, 9, 3]}
obstacles: []
groups:
  - name: west
    count: 8
    start: [-6, 0, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [6, 0, 1.2]
    reference: {type: waypoints, speed: 0.25, points: [[-6, 0, 1.2], [6, 0, 1.2]]}
    controller: grf_heuristic_n8
  - name: south
    count: 8
    start: [0, -6, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [0, 6, 1.2]
    reference: {type: waypoints, speed: 0.25, points: [[0, -6, 1.2], [0, 6, 1.2]]}
    controller: grf_heuristic_n8
  - name: east
    count: 8
    start: [6, 0, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [-6, 0, 1.2]
    reference: {type: waypoints, speed: 0.25, points: [[6, 0, 1.2], [-6, 0, 1.2]]}
    controller: grf_heuristic_n8
  - name: north
    count: 8
    start: [0, 6, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [0, -6, 1.2]
    reference: {type: waypoints, speed: 0.25, points: [[0, 6, 1.2], [0, -6, 1.2]]}
    controller: grf_heuristic_n8
