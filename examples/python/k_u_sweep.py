"""The paper's k_u sweep in a dozen lines: r_dev and t_cal_avg of the doors scene against k_u.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/k_u_sweep.py
"""
from pathlib import Path

import gibbsflock

DOORS = Path(__file__).resolve().parents[2] / "scenarios" / "doors.yaml"
print("k_u   r_dev [m]  t_cal_avg [s]  success")
for k_u in (0.1, 0.2, 0.3, 0.5, 0.7):
    scene = gibbsflock.load_scene(DOORS, overrides={"groups.*.controller.sampler.k_u": k_u})
    m = gibbsflock.run(scene).metrics
    print(f"{k_u:<5} {m['overall']['r_dev']:.4f}     {m['timing']['t_cal_avg']:.6f}       {m['success']}")
