"""A Python port of the `apf_heuristic` controller (plugins/controllers/apf_heuristic.cpp) with
the energies of its preset (scenarios/controllers/apf_heuristic.yaml): the sum of every energy's
heuristic term, saturated at u_max. Each operation is the C++ one, in the same order, on the
same doubles, so a group driven by it follows the C++ controller's trajectory (the tests check
that, python/tests/test_external_apf.py).

    controller = ApfHeuristic()
    u = controller.command(sim.observation(i))   # (ux, uy, uz)
"""
import math

TINY = 1e-9       # distances [m] and speeds [m/s] treated as zero
PARALLEL = 1e-9   # |p x v| / (|p| |v|) below this: head-on


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def norm(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def neg(a):
    return (-a[0], -a[1], -a[2])


class ApfHeuristic:
    """The preset's gains: inter_robot {k_a 12, k_t 2, r_f 0.421, k_av 40}, obstacle_repulsion
    {k_or 20, r_f 0.421, k_n 1.6}, obstacle_direction {k_delta 0.5, k_ob 10}, goal_position
    {k_rp 5, k_rv_prime 0.1}; goal_velocity has no heuristic term."""

    def __init__(self, k_a=12.0, k_t=2.0, r_f=0.421, k_av=40.0, k_or=20.0, k_n=1.6, k_delta=0.5, k_ob=10.0,
                 k_rp=5.0, k_rv_prime=0.1):
        self.k_a, self.k_t, self.r_f, self.k_av = k_a, k_t, r_f, k_av
        self.k_or, self.k_n, self.k_delta, self.k_ob = k_or, k_n, k_delta, k_ob
        self.k_rp, self.k_rv_prime = k_rp, k_rv_prime
        self.d_t = k_t * r_f
        self.tail_slope = -k_a * math.pi / r_f * math.sin(math.pi * k_t)

    def inter_robot(self, p, v, neighbours):
        u = (0.0, 0.0, 0.0)
        for q, w in neighbours:
            pij = sub(p, q)
            d = norm(pij)
            if d > TINY:
                dpsi = -self.k_a * math.pi / self.r_f * math.sin(math.pi * d / self.r_f) if d <= self.d_t \
                    else self.tail_slope
                u = add(u, scale(-dpsi / d, pij))
            u = sub(u, scale(self.k_av, sub(v, w)))
        return u

    def obstacle_repulsion(self, p, obstacles):
        statics = sum(1 for b in obstacles if not b[3])
        rng = self.k_n * self.r_f if statics >= 2 else self.r_f
        u = (0.0, 0.0, 0.0)
        for bp, _, _, _ in obstacles:
            pib = sub(p, bp)
            d = norm(pib)
            if d < rng and d > TINY:
                a = math.pi / (2.0 * rng)
                dpsi = -self.k_or * a * math.cos(a * d) * math.exp(1.0 - math.sin(a * d))
                u = add(u, scale(-dpsi / d, pib))
        return u

    def bypass(self, p, v, b, r_c):
        """The unit bypass direction v_ob of one beta-point inside the risk cone, else None."""
        bp, bv, radius, _ = b
        pib, vib = sub(p, bp), sub(v, bv)
        dp, dv = norm(pib), norm(vib)
        if dp < TINY or dv < TINY or -dot(pib, vib) <= 0.0:
            return None
        theta = math.acos(min(max(-dot(pib, vib) / (dp * dv), -1.0), 1.0))
        theta3 = math.asin(min(1.0, (1.0 + self.k_delta) * (radius + r_c) / dp))
        if not theta < theta3:
            return None
        l1 = (-pib[0] / dp, -pib[1] / dp, -pib[2] / dp)
        l3 = neg(cross(pib, vib))
        c = norm(l3)
        if c > PARALLEL * dp * dv:
            l3 = (l3[0] / c, l3[1] / c, l3[2] / c)
        else:  # head-on: a fixed world axis made orthogonal to l1
            l3 = sub((0.0, 0.0, 1.0), scale(l1[2], l1))
            if norm(l3) < 1e-6:
                l3 = sub((1.0, 0.0, 0.0), scale(l1[0], l1))
            n = norm(l3)
            l3 = (l3[0] / n, l3[1] / n, l3[2] / n)
        l2 = cross(l3, l1)
        v_ob = add(scale(math.cos(theta3), l1), scale(math.sin(theta3), l2))
        n = norm(v_ob)
        return (v_ob[0] / n, v_ob[1] / n, v_ob[2] / n)

    def obstacle_direction(self, p, v, obstacles, r_c):
        u = (0.0, 0.0, 0.0)
        for b in obstacles:
            v_ob = self.bypass(p, v, b, r_c)
            if v_ob is not None:
                u = add(u, scale(self.k_ob, v_ob))
        return u

    def goal_position(self, p, v, ref_p, ref_v):
        pir = sub(p, ref_p)
        d = norm(pir)
        u = scale(-self.k_rv_prime, sub(v, ref_v))
        if d > TINY:
            u = sub(u, scale(self.k_rp * math.exp(d) / d, pir))
        return u

    def command(self, obs):
        """Robot obs's command from its observation (Simulation.observation(i))."""
        clique = obs["clique"]
        p, v = tuple(clique["p"][0]), tuple(clique["v"][0])
        neighbours = [(tuple(clique["p"][k]), tuple(clique["v"][k])) for k in range(1, len(clique["id"]))]
        o = obs["obstacles"]
        obstacles = [(tuple(o["p"][k]), tuple(o["v"][k]), float(o["radius"][k]), bool(o["dynamic"][k]))
                     for k in range(len(o["radius"]))]
        r_c, u_max = obs["limits"]["radius"], obs["limits"]["u_max"]
        u = (0.0, 0.0, 0.0)
        for term in (self.inter_robot(p, v, neighbours), self.obstacle_repulsion(p, obstacles),
                     self.obstacle_direction(p, v, obstacles, r_c),
                     self.goal_position(p, v, tuple(obs["reference"]["p"]), tuple(obs["reference"]["v"]))):
            u = add(u, term)
        n = norm(u)
        if n > u_max:
            u = scale(u_max / n, u)
        return u
