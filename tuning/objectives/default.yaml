# The default tuning objective (docs/tuning.md). Per seed, each term maps a run
# metric through a linear transfer function into [0,1] (1 at `good`, 0 at `bad`),
# the factors are multiplied (Vasarhelyi style: a logical AND of the criteria),
# and F is averaged over the seeds; the tuner minimises 1 - F. Any violation of a
# safety rule (inter-robot > 2 r_c, static > r_c, dynamic > r_c + r_beta, arena)
# on any seed ranks a candidate behind every collision-free one, ordered by how
# deep and how long the violations were.
mode: product
aggregate: mean
# EvoFlock-style floor: a factor never drops below 0.1, so one failing criterion
# does not flatten the product to 0 over large regions.
floor: 0.1
terms:
  - {metric: r_dev, sense: minimize, good: 0.2, bad: 0.6}              # m; the paper's r_dev
  - {metric: u_avg, sense: minimize, good: 0.05, bad: 0.4}             # m/s^2; the paper's u_avg (u_max = 0.4)
  - {metric: L_ratio, sense: minimize, good: 1.05, bad: 1.5}           # path length over the straight start-goal distance
  - {metric: time_to_goal_ratio, sense: minimize, good: 0.8, bad: 1.0} # time to goal over the duration
  - {metric: success, sense: maximize, good: 1, bad: 0}                # the scene's success rule
  - {metric: margin_min, sense: maximize, good: 0.08, bad: 0.0}        # m of clearance beyond the tightest safety rule
safety:
  severity_weight: 10   # colliding candidates: objective = 2 + 10 * severity + (1 - F)
  margin: 0.05          # Ceres: clearance asked beyond each rule (m)
  weight: 10            # Ceres: weight of the safety residuals
ceres:
  loss: huber           # robust loss per seed: huber | cauchy | none
  loss_scale: 1.0
