# tello_ompl — tello.yaml (the paper's real experiment, Sec. IV-B; see its header) with OMPL
# references through each group's openings (planners/, docs/ompl.md) in place of the hand-placed
# waypoints. The planned paths run 1 m before and after each door as the waypoints do, so the
# groups meet at about the same times (within sensing range 25.4-32.5 s, closest at 29.5-30.1 s,
# seeds 1-5).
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
    start: [0.7, -1, 1.2]
    spacing: 0.7033
    jitter: 0.03
    goal: [7, 1, 1.2]
    reference: {type: ompl, via: [purple], speed: 0.2, planner: RRTstar, time_limit: 1.0}
    controller: grf_tello
  - name: orange
    count: 2
    start: [0.7, 1, 1.2]
    spacing: 0.7033
    jitter: 0.03
    goal: [7, -1, 1.2]
    reference: {type: ompl, via: [orange], speed: 0.2, planner: RRTstar, time_limit: 1.0}
    controller: grf_tello
