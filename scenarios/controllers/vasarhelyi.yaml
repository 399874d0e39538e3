# Vasarhelyi et al. (2018), adapted to the double integrator, with the seed
# paper's table ("Algorithm parameters", Vasarhelyi column). The model's
# desired velocity v_d is commanded as u = sat_umax((v_d - v)/tau); the
# self-propulsion term is replaced by tracking of the group's reference
# (docs/baselines.md, "Derivations").
type: vasarhelyi
r0_rep: 0.421      # m (= r_f)
r_cluster: 0.4631  # m, interaction range (= r_s)
p_rep: 3           # 1/s
r0_frict: 0.3      # m
r0_frict_mode: absolute  # not in the paper: r0_frict read as an absolute distance (SwarmLab), not robotsim's offset
k_n: 1.6
k_n_target: none   # not in the paper: the model has no parameter k_n could scale, so k_n is a no-op
C_frict: 0.25
v_frict: 0.1       # m/s
p_frict: 0.3       # 1/s
a_frict: 0.2       # m/s^2
r0_shill: 0.1      # m
v_shill: 0.1       # m/s
p_shill: 0.3       # 1/s
a_shill: 0.2       # m/s^2
dynamic_obstacles: shill  # not in the paper: other-group robots get a shill on their surface moving with them
v_max: 0.3         # not in the paper: the cutoff speed, the robot's v_max
k_track: 0.5       # not in the paper: reference tracking gain (1/s), inferred (docs/baselines.md, "Reading the paper's table")
v_nav_max: 0.3     # not in the paper: bound of the tracking correction (m/s), v_max
tau: 0.05          # not in the paper: velocity-to-acceleration time constant (s), = dt as in SwarmLab
