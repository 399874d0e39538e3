# doors_n2_ompl — doors_n2.yaml with OMPL references through each group's openings
# (planners/, docs/ompl.md) in place of the hand-placed waypoints.
# doors_n2 — the door scene with 2 robots per group, for the paper's scalability
# table. Gains as for n = 4 (the paper: "the setup for n = 2 is the same as for n = 4").
name: doors_n2_ompl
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
    count: 2
    start: [1, -1.5, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [15, 1.5, 1.2]
    reference: {type: ompl, via: [purple], speed: 0.25, planner: RRTstar, time_limit: 1.0}
    controller: grf_heuristic
  - name: orange
    count: 2
    start: [15, -1.5, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [1, 1.5, 1.2]
    reference: {type: ompl, via: [orange], speed: 0.25, planner: RRTstar, time_limit: 1.0}
    controller: grf_heuristic
