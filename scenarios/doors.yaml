# doors — the paper's scene (docs/algorithm.md, "The doors scene"): two groups of four UAVs
# that do not communicate, each following its own reference through its own
# door frames, crossing diagonally between the walls near (8, 0, 1.2).
name: doors
seed: 1
time: {dt: 0.05, duration: 80.0}
robot: {radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}
arena: {min: [0, -3, 0], max: [16, 3, 3]}
obstacles:
  - type: door_walls
    thickness: 0.1
    height: 2.5
    walls:
      - x: 5
        openings:
          - {tag: purple, y: -1.5, z: 1.2, width: 1.0, height: 1.0}
          - {tag: orange, y: 1.5, z: 1.2, width: 1.0, height: 1.0}
      - x: 11
        openings:
          - {tag: purple, y: 1.5, z: 1.2, width: 1.0, height: 1.0}
          - {tag: orange, y: -1.5, z: 1.2, width: 1.0, height: 1.0}
  - type: cylinders
    cylinders: [{center: [8, 1.2], radius: 0.15}, {center: [8, -1.2], radius: 0.15}]
  - type: boxes
    boxes: []
  - type: moving_spheres
    spheres: []
groups:
  - name: purple
    count: 4
    start: [1, -1.5, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [15, 1.5, 1.2]
    reference:
      type: waypoints
      speed: 0.25
      points: [[1, -1.5, 1.2], [4, -1.5, 1.2], [6, -1.5, 1.2], [10, 1.5, 1.2], [12, 1.5, 1.2], [15, 1.5, 1.2]]
    controller: grf_heuristic
  - name: orange
    count: 4
    start: [15, -1.5, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [1, 1.5, 1.2]
    reference:
      type: waypoints
      speed: 0.25
      points: [[15, -1.5, 1.2], [12, -1.5, 1.2], [10, -1.5, 1.2], [6, 1.5, 1.2], [4, 1.5, 1.2], [1, 1.5, 1.2]]
    controller: grf_heuristic
