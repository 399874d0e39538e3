# tello_ompl — tello.yaml with OMPL references through each group's openings
# (planners/, docs/ompl.md) in place of the hand-placed waypoints.
# tello — the paper's real-experiment setting: two groups of two Tello drones,
# each through its own door frame, meeting at the same altitude behind the wall.
# r_c = r_beta = 0.1 m, v_max = 0.24 m/s, u_max = 0.75 m/s^2, dt = 0.02 s, H = 0.06 s,
# r_s = 0.7736 m (the geometry is ours: the paper does not publish it).
name: tello_ompl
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
    start: [1, -1, 1.2]
    spacing: 0.7033
    jitter: 0.03
    goal: [7, 1, 1.2]
    reference: {type: ompl, via: [purple], speed: 0.2, planner: RRTstar, time_limit: 1.0}
    controller: grf_tello
  - name: orange
    count: 2
    start: [7, -1, 1.2]
    spacing: 0.7033
    jitter: 0.03
    goal: [1, 1, 1.2]
    reference: {type: ompl, via: [orange], speed: 0.2, planner: RRTstar, time_limit: 1.0}
    controller: grf_tello
