"""Energy terms written in Python for the tests (test_python_energy.py): goal_position ported
operation for operation (so that the controls equal the C++ term's), and terms that fail."""
import math

import numpy as np

TINY = 1e-9
calls = {"unary": 0, "heuristic": 0}


class GoalPosition:
    """plugins/energies/goal_position.cpp: psi = k_rp (exp(|p - r|) - 1), heuristic
    -k_rv_prime (v - v_r) - k_rp exp(d) / d (p - r)."""

    def __init__(self, k_rp=5.0, k_rv_prime=0.1):
        self.k_rp, self.k_rv_prime = k_rp, k_rv_prime

    def unary(self, p, v, member):
        calls["unary"] += 1
        d = p - member["reference_p"]
        dist = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
        return self.k_rp * (np.array([math.exp(x) for x in dist]) - 1.0)

    def heuristic(self, state):
        calls["heuristic"] += 1
        p, v, rp, rv = state["p"], state["v"], state["reference_p"], state["reference_v"]
        pir = [p[k] - rp[k] for k in range(3)]
        d = math.sqrt(pir[0] * pir[0] + pir[1] * pir[1] + pir[2] * pir[2])
        u = [-self.k_rv_prime * (v[k] - rv[k]) for k in range(3)]
        if d > TINY:
            s = self.k_rp * math.exp(d) / d
            u = [u[k] - s * pir[k] for k in range(3)]
        return u


class NumpyGoalPosition(GoalPosition):
    """The same potential in plain numpy (np.exp), as one would prototype it."""

    def unary(self, p, v, member):
        return self.k_rp * (np.exp(np.linalg.norm(p - member["reference_p"], axis=1)) - 1.0)


class Faulty:
    """Raises from its 20th unary call on."""

    def __init__(self, after=20):
        self.after, self.n = after, 0

    def unary(self, p, v, member):
        self.n += 1
        if self.n >= self.after:
            raise ValueError("the term gave up")
        return np.zeros(len(p))


class WrongShape:
    def unary(self, p, v, member):
        return np.zeros(len(p) + 1)


class NoUnary:
    pass


class KeepingGoalPosition(GoalPosition):
    """Keeps every candidate block it is given beside a copy of it made during the call."""
    kept = []

    def unary(self, p, v, member):
        KeepingGoalPosition.kept.append((p, p.copy()))
        return super().unary(p, v, member)
