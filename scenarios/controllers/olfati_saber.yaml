# Olfati-Saber (2006), Algorithm 3, with the seed paper's table ("Algorithm
# parameters", Olfati-saber column). Distances are Euclidean; the controller
# takes their sigma-norms. See docs/baselines.md ("Reading the paper's table").
type: olfati_saber
d_alpha: 0.421     # m, desired inter-robot distance (= r_f)
r_alpha: 0.4631    # m, alpha interaction range (= r_s)
d_beta: 0.421      # m, desired robot-obstacle distance d'
r_beta: 0.4631     # m, Olfati's r' (the table's second "r_alpha" row): beta perception range
k_n: 1.6           # d_beta -> k_n d_beta while >= 2 static beta-points are perceived
a: 8
b: 10
h: 0.4
h_beta: 0.4        # not in the paper: the table has a single h, used for the beta bump too
c1_alpha: 1
c2_alpha: 1
c1_beta: 1.5
c2_beta: 1
c1_gamma: 0.4
c2_gamma: 1.2649110640673518  # not in the paper: 2 sqrt(c1_gamma), Olfati-Saber's critical-damping convention
epsilon: 0.1       # not in the paper: Olfati-Saber's sigma-norm epsilon
pre_saturate: false  # not in the paper: the host's saturation (|u| <= u_max, then |v| <= v_max) is used
