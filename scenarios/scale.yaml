# scale — one group in open space crossing a field of pillars, for the
# scaling benchmarks: set the robot count with --set groups.flock.count=N. The
# start lattice keeps its spacing, so the density inside the flock is the same
# for every N (N = 1000 is a 32 x 32 square of 13 m).
name: scale
seed: 1
time: {dt: 0.05, duration: 60.0}
robot: {radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}
arena: {min: [0, -20, 0], max: [70, 20, 4]}
obstacles:
  - type: cylinders
    cylinders: [{center: [22, -16], radius: 0.15}, {center: [22, -12], radius: 0.15}, {center: [22, -8], radius: 0.15}, {center: [22, -4], radius: 0.15}, {center: [22, 0], radius: 0.15}, {center: [22, 4], radius: 0.15}, {center: [22, 8], radius: 0.15}, {center: [22, 12], radius: 0.15}, {center: [22, 16], radius: 0.15}, {center: [26, -16], radius: 0.15}, {center: [26, -12], radius: 0.15}, {center: [26, -8], radius: 0.15}, {center: [26, -4], radius: 0.15}, {center: [26, 0], radius: 0.15}, {center: [26, 4], radius: 0.15}, {center: [26, 8], radius: 0.15}, {center: [26, 12], radius: 0.15}, {center: [26, 16], radius: 0.15}, {center: [30, -16], radius: 0.15}, {center: [30, -12], radius: 0.15}, {center: [30, -8], radius: 0.15}, {center: [30, -4], radius: 0.15}, {center: [30, 0], radius: 0.15}, {center: [30, 4], radius: 0.15}, {center: [30, 8], radius: 0.15}, {center: [30, 12], radius: 0.15}, {center: [30, 16], radius: 0.15}, {center: [34, -16], radius: 0.15}, {center: [34, -12], radius: 0.15}, {center: [34, -8], radius: 0.15}, {center: [34, -4], radius: 0.15}, {center: [34, 0], radius: 0.15}, {center: [34, 4], radius: 0.15}, {center: [34, 8], radius: 0.15}, {center: [34, 12], radius: 0.15}, {center: [34, 16], radius: 0.15}, {center: [38, -16], radius: 0.15}, {center: [38, -12], radius: 0.15}, {center: [38, -8], radius: 0.15}, {center: [38, -4], radius: 0.15}, {center: [38, 0], radius: 0.15}, {center: [38, 4], radius: 0.15}, {center: [38, 8], radius: 0.15}, {center: [38, 12], radius: 0.15}, {center: [38, 16], radius: 0.15}]
groups:
  - name: flock
    count: 8
    start: [10, 0, 2]
    spacing: 0.421
    jitter: 0.05
    goal: [25, 0, 2]
    reference:
      type: waypoints
      speed: 0.25
      points: [[10, 0, 2], [60, 0, 2]]
    controller: grf_heuristic
