# Example entries the contract kit (testing/) builds the shipped plugins from, in
# ctest (tests/CMakeLists.txt): a type listed here runs with exactly these entries,
# any other with its declared defaults. Plugins with required parameters need one
# (obstacle sources, references, controllers); others also run in their other modes.
# An entry is a mapping of parameters, or the path of a preset (relative to this file).

# energies: the defaults and the other modes
inter_robot:
  - {}
  - {cosine: libm}
obstacle_direction:
  - {}
  - {u_go: per_obstacle}
  - {delta_as: band_fraction}
obstacle_repulsion:
  - {}
  - {gate: risk_cone, k_delta: 0.7}

# samplers: the defaults and a coarse, wide variant
heuristic_cone:
  - {}
  - {k_theta: 5, k_phi: 3, n_u: 3, k_u: 0.7, include_zero: true, frame: heuristic}
  - {exact_heuristic: false}
uniform:
  - {}
  - {k_theta: 7, k_phi: 5, n_u: 1, include_zero: true}

# obstacle sources
boxes:
  - boxes:
      - {center: [4, 0, 1], size: [0.6, 0.4, 1.2], yaw: 0.4}
      - {center: [6, 1, 0.5], size: [2, 0.1, 1]}
      - {center: [9, -1, 2], size: [0.3, 0.3, 0.3], yaw: -2.0}
cylinders:
  - cylinders:
      - {center: [8, 1.2], radius: 0.15}
      - {center: [8, -1.2], radius: 0.3, z_min: 0.5, z_max: 2.0}
door_walls:  # the doors scene's walls (scenarios/doors.yaml)
  - thickness: 0.1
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
moving_spheres:
  - spheres:
      - {radius: 0.12, speed: 0.2, waypoints: [[2, 0, 1], [6, 0, 1]]}
      - {radius: 0.2, speed: 0.3, loop: true, waypoints: [[8, -1, 1.5], [10, 1, 1.5], [9, 2, 2]]}

# references (their parameters' round trip; the kit has no reference contract yet)
waypoints:
  - {speed: 0.2, points: [[2, 0, 1.2], [8, 1, 1.2], [14, 0, 1.2]]}

# controllers: the shipped presets
apf_heuristic: [../../scenarios/controllers/apf_heuristic.yaml]
grf_predictive:
  - ../../scenarios/controllers/grf_heuristic.yaml
  - ../../scenarios/controllers/grf_paper.yaml
  - ../../scenarios/controllers/grf_uniform.yaml
  - ../../scenarios/controllers/grf_uniform_filtered.yaml
  - ../../scenarios/controllers/grf_paper_n8.yaml
  - type: grf_predictive
    coupling: whole_clique
    sampler: {type: heuristic_cone, exact_heuristic: false}
    energies:
      - {type: inter_robot}
      - {type: obstacle_repulsion, gate: risk_cone}
      - {type: obstacle_direction, delta_as: band_fraction}
      - {type: goal_position}
      - {type: goal_velocity}
olfati_saber: [../../scenarios/controllers/olfati_saber.yaml]
vasarhelyi: [../../scenarios/controllers/vasarhelyi.yaml]

# sensing models: noisy's defaults are exact (the sensing contracts skip it), so
# also the settings the scenes use and a lossy one with short memory
noisy:
  - {}
  - {position_noise: 0.02, velocity_noise: 0.02, delay: 0.1, packet_loss: 0.1}
  - {position_noise: 0.01, delay: 0.05, extrapolate: false}
  - {packet_loss: 0.3, max_age: 0.2, obstacle_noise: false}
