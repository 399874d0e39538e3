# args: run {scene} --out {tmp}/out --quiet
# exit: 2
# expect: Unknown obstacle plugin type 'door_wall'. Did you mean 'door_walls'? Known obstacle types: 
# absent: {tmp}/out/metrics.json
name: mini
seed: 1
time: {dt: 0.05, duration: 2.0}
robot: {radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}
arena: {min: [0, -3, 0], max: [16, 3, 3]}
obstacles:
  - type: door_wall
    walls:
      - x: 5
        openings:
          - {tag: purple, y: -1.5, z: 1.2, width: 1.0, height: 1.0}
  - type: cylinders
    cylinders: [{center: [8, 1.2], radius: 0.15}]
groups:
  - name: purple
    count: 4
    start: [1, -1.5, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [3, -1.5, 1.2]
    reference: {type: waypoints, speed: 0.25, points: [[1, -1.5, 1.2], [3, -1.5, 1.2]]}
    controller: grf_heuristic
