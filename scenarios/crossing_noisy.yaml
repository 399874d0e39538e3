# crossing_noisy — the four-way crossing (crossing.yaml) heard through a poor
# network: 2 cm / 2 cm/s Gaussian noise, every heard state 100 ms old, 10 % of
# the states lost (the last one received is used, with its age, up to 0.5 s).
# Heard states are extrapolated by their age (extrapolate, the default) and the
# safety filter widens its distance by what the age allows (age_margin).
# docs/sensing.md, "Delay"; scripts/delay_table.py measures it.
name: crossing_noisy
seed: 1
time: {dt: 0.05, duration: 70.0}
robot: {radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}
arena: {min: [-9, -9, 0], max: [9, 9, 3]}
sensing: {position_noise: 0.02, velocity_noise: 0.02, delay: 0.1, packet_loss: 0.1, max_age: 0.5}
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
