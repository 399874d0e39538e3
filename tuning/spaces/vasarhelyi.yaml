# Vasarhelyi et al. (2018) flocking parameters (preset vasarhelyi; the seed
# paper's table is the start point): repulsion, alignment ("friction"), shill
# agents for walls, and the reference tracking gain. r_cluster = r_s stays fixed.
preset: vasarhelyi
parameters:
  - {path: groups.*.controller.p_rep, lower: 0.3, upper: 100, scale: log}
  - {path: groups.*.controller.r0_rep, lower: 0.3, upper: 0.46}
  - {path: groups.*.controller.C_frict, lower: 0.01, upper: 1, scale: log}
  - {path: groups.*.controller.v_frict, lower: 0.01, upper: 0.6, scale: log}
  - {path: groups.*.controller.p_frict, lower: 0.05, upper: 5, scale: log}
  - {path: groups.*.controller.a_frict, lower: 0.05, upper: 2, scale: log}
  - {path: groups.*.controller.r0_frict, lower: 0.0, upper: 0.5}
  - {path: groups.*.controller.r0_shill, lower: 0.0, upper: 0.4}
  - {path: groups.*.controller.v_shill, lower: 0.01, upper: 1.0, scale: log}
  - {path: groups.*.controller.p_shill, lower: 0.05, upper: 20, scale: log}
  - {path: groups.*.controller.a_shill, lower: 0.05, upper: 5, scale: log}
  - {path: groups.*.controller.k_track, lower: 0.1, upper: 3, scale: log}
