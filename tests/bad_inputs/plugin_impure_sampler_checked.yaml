# args: run {scene} --out {tmp}/out --quiet --check-plugins
# exit: 4
# expect: sampler 'broken_sampler' (type broken_sampler) is not a pure function of its inputs
# expect: sample() called twice with the same inputs gave different candidates
# absent: {tmp}/out/metrics.json
name: mini
seed: 1
time: {dt: 0.05, duration: 1.0}
robot: {radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}
arena: {min: [0, -3, 0], max: [16, 3, 3]}
groups:
  - name: purple
    count: 2
    start: [1, -1.5, 1.2]
    goal: [3, -1.5, 1.2]
    reference: {type: waypoints, speed: 0.25, points: [[1, -1.5, 1.2], [3, -1.5, 1.2]]}
    controller:
      type: grf_predictive
      horizon: 0.15
      sampler: {type: broken_sampler, fault: nondeterministic, library: {test_plugins}/libgibbsflock_broken_sampler.so}
      energies:
        - {type: goal_velocity, k_rv: 15}
