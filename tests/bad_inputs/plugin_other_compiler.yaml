# args: --plugin-path {tmp}/plugins run {scene} --out {tmp}/out --quiet
# setup: mkdir {tmp}/plugins && cp {test_plugins}/libgibbsflock_wrong_fingerprint.so {tmp}/plugins/
# exit: 3
# expect: energy type 'wrong_fingerprint_energy' is in a plugin library that could not be loaded
# expect: was built differently
# expect: same compiler
# absent: {tmp}/out/metrics.json
name: mini
seed: 1
time: {dt: 0.05, duration: 2.0}
robot: {radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}
arena: {min: [0, -3, 0], max: [16, 3, 3]}
groups:
  - name: purple
    count: 2
    start: [1, -1.5, 1.2]
    goal: [3, -1.5, 1.2]
    reference: {type: waypoints, speed: 0.25, points: [[1, -1.5, 1.2], [3, -1.5, 1.2]]}
    controller:
      type: apf_heuristic
      energies:
        - {type: goal_velocity, k_rv: 15}
        - {type: wrong_fingerprint_energy}
