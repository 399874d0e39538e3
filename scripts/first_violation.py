#!/usr/bin/env python3
"""First violation of a run, explained from grf_predictive's trace.

Runs the scene once, finds the first step at which a safety rule is violated
(distances.csv: inter-robot <= 2 r_c, static <= r_c, other-group robot <= 2 r_c)
and the robots involved, runs it again with the controller's `trace` option for
the steps before it, and prints, for those robots and each traced step: the
chosen candidate against the best candidate that stays clear (look-ahead
clearance >= 0), each split by energy term; the sector of every dynamic threat;
and the marginal of the chosen candidate.

  scripts/first_violation.py BUILD_DIR SCENE.yaml --controller grf_heuristic_n6 --seed 1 \
      --set 'groups.*.controller.safety_filter.enabled=false' [--window 30] [--out DIR]
"""
import argparse, csv, json, math, os, subprocess, sys

R_C = 0.12


def run(build, scene, extra, out, sets=()):
    cmd = [os.path.join(build, 'bin', 'gibbsflock'), 'run', scene, *extra, '--out', out, '--quiet', '--force',
           '--threads', '1']
    for s in sets:
        cmd += ['--set', s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def first_violation(out, dt):
    with open(os.path.join(out, 'distances.csv')) as f:
        for row in csv.DictReader(f):
            for col, lim, rule in (('nearest_other_robot', 2 * R_C, 'dynamic'), ('nearest_neighbour', 2 * R_C, 'inter'),
                                   ('static_clearance', R_C, 'static')):
                if row[col] != '' and float(row[col]) <= lim:
                    return int(round(float(row['t']) / dt)), int(row['id']), rule, float(row[col])
    return None


def partner(out, step, dt, rid):
    pos = {}
    with open(os.path.join(out, 'trajectory.csv')) as f:
        for row in csv.DictReader(f):
            if int(round(float(row['t']) / dt)) == step:
                pos[int(row['id'])] = (row['group'], [float(row[k]) for k in ('px', 'py', 'pz')])
    g, p = pos[rid]
    best = min((math.dist(p, q), j) for j, (h, q) in pos.items() if j != rid)
    return best[1]


SHORT = {'inter_robot': 'ar', 'obstacle_repulsion': 'or', 'obstacle_direction': 'od', 'goal_position': 'rp',
         'goal_velocity': 'rv'}


def fmt_terms(c):
    t = ' '.join(f"{SHORT.get(k, k)}={v:7.3f}" for k, v in c['unary'].items() if k != 'inter_robot')
    pair = sum(c['pair'].values())
    return f"{t} pair={pair:7.3f} | total={sum(c['unary'].values()) + pair:8.3f} q={c['q']:.3g}"


def explain(trace, ids, last):
    for line in open(trace):
        r = json.loads(line)
        if r['id'] not in ids or r['step'] > last:
            continue
        cs = r['cands']
        ch = cs[r['best']]
        print(f"\nstep {r['step']} t={r['t']:.2f} robot {r['id']}  |u_g|={math.hypot(*r['u_g']):.1f}  candidates {len(cs)}"
              f"  q_max={ch['q']:.3f}")
        print('  heuristic: ' + ' '.join(f"{k}={math.hypot(*v):.1f}" for k, v in r['heuristic'].items()))
        for th in r['threats']:
            if th['dynamic']:
                print(f"  threat d={th['d']:.3f} closing={th['closing']:.3f} theta={math.degrees(th['theta']):5.1f} "
                      f"theta_I={math.degrees(th['theta_I']):5.1f} theta_III={math.degrees(th['theta_III']):5.1f} "
                      f"z={th['z']:.2f} sector {th['sector']}")
        safe = [m for m, c in enumerate(cs) if c['clear_look'] >= 0]
        print(f"  chosen #{r['best']:2d} u={[round(x, 2) for x in ch['u']]} clear_H={ch['clear_H']:.3f} "
              f"clear_look={ch['clear_look']:.3f}\n    {fmt_terms(ch)}")
        if safe:
            m = max(safe, key=lambda k: cs[k]['q'])
            c = cs[m]
            print(f"  best safe #{m:2d} of {len(safe)} u={[round(x, 2) for x in c['u']]} clear_H={c['clear_H']:.3f} "
                  f"clear_look={c['clear_look']:.3f}\n    {fmt_terms(c)}")
        else:
            best = max(range(len(cs)), key=lambda k: cs[k]['clear_look'])
            print(f"  no candidate stays clear over the look-ahead; largest clearance #{best} "
                  f"{cs[best]['clear_look']:.3f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('build')
    ap.add_argument('scene')
    ap.add_argument('--controller', required=True)
    ap.add_argument('--seed', required=True)
    ap.add_argument('--set', action='append', default=[])
    ap.add_argument('--window', type=int, default=30, help='steps traced before the violation')
    ap.add_argument('--out', default='/tmp/first_violation')
    ap.add_argument('--dt', type=float, default=0.05)
    a = ap.parse_args()
    extra = ['--controller', a.controller, '--seed', a.seed]
    run(a.build, a.scene, extra, a.out, a.set)
    v = first_violation(a.out, a.dt)
    if v is None:
        print('no violation')
        return 0
    step, rid, rule, dist = v
    other = partner(a.out, step, a.dt, rid)
    print(f"first violation: step {step} (t={step * a.dt:.2f}) rule {rule} robot {rid} with {other} at {dist:.4f} m")
    trace = os.path.join(a.out + '-trace', 'trace.jsonl')
    os.makedirs(os.path.dirname(trace), exist_ok=True)
    if os.path.exists(trace):
        os.remove(trace)
    # The control at step k moves the robots to step k + 1: trace up to step - 1.
    sets = a.set + [f'groups.*.controller.trace.file={trace}', f'groups.*.controller.trace.from_step={step - a.window}',
                    f'groups.*.controller.trace.to_step={step - 1}']
    run(a.build, a.scene, extra, a.out + '-trace', sets)
    explain(trace, {rid, other}, step - 1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
