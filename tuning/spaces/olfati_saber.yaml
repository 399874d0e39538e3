# Olfati-Saber's flocking gains (preset olfati_saber; the seed paper's table is
# the start point). The geometry (d_alpha, r_alpha = r_s, r_beta) and the
# sigma-norm epsilon stay fixed.
preset: olfati_saber
parameters:
  - {path: groups.*.controller.c1_alpha, lower: 0.1, upper: 10, scale: log}
  - {path: groups.*.controller.c2_alpha, lower: 0.1, upper: 10, scale: log}
  - {path: groups.*.controller.c1_beta, lower: 0.1, upper: 20, scale: log}
  - {path: groups.*.controller.c2_beta, lower: 0.1, upper: 10, scale: log}
  - {path: groups.*.controller.c1_gamma, lower: 0.05, upper: 2, scale: log}
  - {path: groups.*.controller.c2_gamma, lower: 0.1, upper: 5, scale: log}
  - {path: groups.*.controller.d_beta, lower: 0.15, upper: 0.46}   # > r_c = 0.12, the static rule
  - {path: groups.*.controller.h, lower: 0.05, upper: 0.95}  # declared (0, 1), open: explicit bounds needed
