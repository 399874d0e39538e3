#!/usr/bin/python3
"""Convergence figure of a `gibbsflock tune` folder: DIR/tuning.json -> DIR/fig_convergence.png.

Every evaluation's objective (lower is better; >= 2 means a safety violation on some
training seed, drawn in the top band), the best so far, the stage boundaries, and the
default / tuned objective on the held-out seeds when they were run."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(folder):
    with open(os.path.join(folder, "tuning.json")) as f:
        doc = json.load(f)
    ev = doc.get("evaluations", [])
    if not ev:
        print("no evaluations in tuning.json", file=sys.stderr)
        return 1
    idx = [e["index"] for e in ev]
    obj = [e["objective"] for e in ev]
    best, b = [], float("inf")
    for v in obj:
        b = min(b, v)
        best.append(b)
    fig, ax = plt.subplots(figsize=(8, 5.2))
    ok = [(i, v) for i, v in zip(idx, obj) if v < 2]
    bad = [(i, v) for i, v in zip(idx, obj) if v >= 2]
    if ok:
        ax.scatter(*zip(*ok), s=8, color="tab:blue", alpha=0.5, label="evaluation (collision-free)")
    top = max([v for _, v in ok], default=1.0)
    band = max(1.05, top * 1.05)
    if bad:
        ax.scatter([i for i, _ in bad], [band] * len(bad), s=10, marker="x", color="tab:red", alpha=0.6,
                   label="evaluation with a safety violation (objective >= 2, clipped)")
    ax.step(idx, [min(v, band) for v in best], where="post", color="black", lw=1.5, label="best so far")
    stage = None
    for e in ev:
        if e["stage"] != stage:
            stage = e["stage"]
            ax.axvline(e["index"], color="grey", ls=":", lw=0.8)
            ax.text(e["index"], band * 1.0, " " + stage, fontsize=7, color="grey", va="top", rotation=90)
    hold = doc.get("holdout")
    if hold:
        for key, color in (("default", "tab:orange"), ("tuned", "tab:green")):
            v = hold[key]["objective"]
            ax.axhline(min(v, band), color=color, ls="--", lw=1,
                       label="%s on held-out seeds (%.3f)" % (key, v))
    lo = min(v for _, v in ok) if ok else 0.0
    ax.set_ylim(max(0.0, lo - 0.1 * (band - lo)) if lo >= 0 else lo - 0.05, band * 1.08)
    ax.set_xlabel("evaluation (each = one run per training seed)")
    ax.set_ylabel("objective (lower is better)")
    preset = doc.get("preset", {}).get("base", "?")
    ax.set_title("tuning %s on %s: %s, %d evaluations" % (preset, doc.get("scene_name", "?"),
                                                       doc.get("settings", {}).get("backend", "?"), len(ev)))
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    fig.tight_layout()
    out = os.path.join(folder, "fig_convergence.png")
    fig.savefig(out, dpi=120)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: plot_convergence.py TUNING_DIR", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
