# Vasarhelyi et al. (2018) flocking parameters (preset vasarhelyi; the seed
# paper's table is the start point): repulsion, alignment ("friction"), shill
# agents for walls, and the reference tracking gain. r_cluster = r_s stays fixed.
# 8 parameters (the space had 12): CRS2's population is 10 (n + 1), 90 instead
# of 130, which leaves more of a 400-evaluation budget for the search itself
# (with 12, 2 of 10 tuner seeds gave a preset that fails held-out seeds; docs/tuning.md).
# Dropped (left at the preset's values); each only shapes the alignment slack, which
# C_frict alone can switch off, and among the 500 best points of the 2000-evaluation tune:
#   v_frict: spread over 0.01-0.33 of [0.01, 0.6], so irrelevant
#   p_frict: spread over the whole of [0.05, 5], so irrelevant
#   r0_frict: spread over 0-0.41 of [0, 0.5], so irrelevant
#   a_frict: stayed in the top fifth of its log range, which only widens the slack (weaker alignment), as a small C_frict does
preset: vasarhelyi
parameters:
  - {path: groups.*.controller.p_rep, lower: 0.3, upper: 100, scale: log}
  - {path: groups.*.controller.r0_rep, lower: 0.3, upper: 0.46}
  # lower 0.01 -> 0.001: the 2000-evaluation optimum sat on 0.01 (alignment off); lets the tuner turn it fully off
  - {path: groups.*.controller.C_frict, lower: 0.001, upper: 1, scale: log}
  - {path: groups.*.controller.r0_shill, lower: 0.0, upper: 0.4}
  # [0.01, 1] -> [0.1, 3]: the 2000-evaluation optimum was on the upper bound 1; every tune found 0.7 or more, lower = the paper's 0.1
  - {path: groups.*.controller.v_shill, lower: 0.1, upper: 3.0, scale: log}
  # [0.05, 20] -> [0.3, 50]: 2000-eval optimum 17 near the bound; below the paper's 0.3 the braking zone spans metres (docs/baselines.md, "Edge cases")
  - {path: groups.*.controller.p_shill, lower: 0.3, upper: 50, scale: log}
  # [0.05, 5] -> [0.2, 100]: 2000-eval optimum 4.7 near the bound; a large a_shill keeps the braking curve steep; lower = the paper's 0.2
  - {path: groups.*.controller.a_shill, lower: 0.2, upper: 100, scale: log}
  # [0.1, 3] -> [0.05, 5]: the 2000-eval optimum is 2.2; 400-evaluation tunes also find a mode at 0.08-0.17, at or near the old lower bound
  - {path: groups.*.controller.k_track, lower: 0.05, upper: 5, scale: log}
