# tello — the paper's real-experiment setting (Sec. IV-B): two groups of two Tello drones start on
# the same side of one wall, each flies through its own door frame, and the groups cross behind the
# wall at the same altitude. Both references pass (6, 0, 1.2) at t = 28.6 s, so the groups must avoid
# each other; they are within sensing range (centre distance <= r_s + r_c) from t = 25.5 s to 32.6 s,
# closest at 29.3-30.3 s (seeds 1-5), the paper's manoeuvre at t = 26-32 s (docs/scenarios.md).
# r_c = r_beta = 0.1 m, v_max = 0.24 m/s, u_max = 0.75 m/s^2, dt = 0.02 s, H = 0.06 s,
# r_s = 0.7736 m (the paper's); the geometry and timing are ours: the paper does not publish them.
name: tello
seed: 1
time: {dt: 0.02, duration: 45.0}
robot: {radius: 0.1, v_max: 0.24, u_max: 0.75, sensing_radius: 0.7736}
arena: {min: [0, -2.5, 0], max: [8, 2.5, 2.5]}
obstacles:
  - type: door_walls
    thickness: 0.1
    height: 2.2
    walls:
      - x: 4
        openings:
          - {tag: purple, y: -1.0, z: 1.2, width: 1.2, height: 1.2}
          - {tag: orange, y: 1.0, z: 1.2, width: 1.2, height: 1.2}
groups:
  - name: purple
    count: 2
    start: [0.7, -1, 1.2]
    spacing: 0.7033
    jitter: 0.03
    goal: [7, 1, 1.2]
    reference:
      type: waypoints
      speed: 0.2
      points: [[0.7, -1, 1.2], [3, -1, 1.2], [5, -1, 1.2], [7, 1, 1.2]]
    controller: grf_tello
  - name: orange
    count: 2
    start: [0.7, 1, 1.2]
    spacing: 0.7033
    jitter: 0.03
    goal: [7, -1, 1.2]
    reference:
      type: waypoints
      speed: 0.2
      points: [[0.7, 1, 1.2], [3, 1, 1.2], [5, 1, 1.2], [7, -1, 1.2]]
    controller: grf_tello
