#!/usr/bin/python3
"""Figures for a gibbsflock result folder (a run, a comparison or a sweep).

    /usr/bin/python3 scripts/figures.py RESULTS_DIR [--out DIR] [--quiet]

RESULTS_DIR is one of
  * a RUN folder (trajectory.csv, scene.json, metrics.json, reference_<group>.csv),
  * a COMPARISON folder (comparison.json, <controller>/seed<N>/ run folders),
  * a SWEEP folder (sweep.json).
Every figure is written as fig_<name>.png and fig_<name>.svg into --out
(default: RESULTS_DIR):
  fig_trajectories    3-D paths from the paper's two view angles, one column per controller
  fig_metrics         the paper's performance-comparison bars (mean +- std over seeds)
  fig_min_distances   minimum robot-robot / static / dynamic distances over time
  fig_sweep           t_cal_avg, r_dev and candidates per robot-step against the swept parameter

Exit codes: 0 figures written, 2 invalid input (missing or malformed file, or
nothing plottable), 3 matplotlib/numpy missing (run Debian's /usr/bin/python3),
5 output folder unusable.  Errors go to stderr; nothing fails silently.
"""
import argparse
import csv
import json
import math
import os
import sys

EXIT_INPUT, EXIT_DEPENDENCY, EXIT_OUTPUT = 2, 3, 5
PROG = "figures.py"

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib import colors as mcolors
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection
except ImportError as e:  # pragma: no cover - depends on the interpreter
    sys.stderr.write(f"{PROG}: error: {e}; run the script with Debian's /usr/bin/python3 "
                     "(python3-matplotlib, python3-numpy)\n")
    sys.exit(EXIT_DEPENDENCY)

# The paper's view angles (MATLAB view(az, el)) for the trajectory figure.  MATLAB measures az
# from the -y axis, matplotlib's azim from the +x axis (both counter-clockwise), so azim = az - 90.
PAPER_VIEWS = [(-135.0, 42.0), (121.0, 38.0)]
MAX_PATH_POINTS = 500  # per robot and panel in the 3-D figure (decimation keeps it fast and the SVG small)
DPI = 130


class InputError(Exception):
    """A missing or malformed input file: exit code 2."""


class OutputError(Exception):
    """The output folder cannot be written: exit code 5."""


# ----------------------------------------------------------------------------- reading


def load_json(path, what):
    if not os.path.isfile(path):
        raise InputError(f"{path}: missing ({what})")
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read: {e}")
    except ValueError as e:
        raise InputError(f"{path}: not valid JSON: {e}")
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a JSON object at the top level")
    return data


def get(d, key, path, kind=None, where=""):
    """d[key], checked: a clear error naming the file and the key when absent or mistyped."""
    if not isinstance(d, dict) or key not in d:
        raise InputError(f"{path}: missing key '{where}{key}'")
    v = d[key]
    if kind == "number":
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{path}: '{where}{key}' must be a finite number, got {v!r}")
    elif kind == "vec2" or kind == "vec3":
        n = 2 if kind == "vec2" else 3
        if (not isinstance(v, list) or len(v) != n
                or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v)):
            raise InputError(f"{path}: '{where}{key}' must be a list of {n} numbers, got {v!r}")
        v = np.asarray(v, dtype=float)
    elif kind is not None and not isinstance(v, kind):
        raise InputError(f"{path}: '{where}{key}' has the wrong type ({type(v).__name__})")
    return v


def opt_number(v):
    """A metric value that may be null (never observed) -> float or None."""
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return float(v) if math.isfinite(v) else None


def warn(msg):
    sys.stderr.write(f"{PROG}: warning: {msg}\n")


def load_scene(path):
    s = load_json(path, "scene geometry written by gibbsflock run")
    arena = get(s, "arena", path, dict)
    scene = {
        "arena_min": get(arena, "min", path, "vec3", "arena."),
        "arena_max": get(arena, "max", path, "vec3", "arena."),
        "robot_radius": float(get(s, "robot_radius", path, "number")),
        "boxes": [], "cylinders": [], "spheres": [], "openings": [], "groups": [],
    }
    if not np.all(scene["arena_max"] > scene["arena_min"]):
        raise InputError(f"{path}: arena.max must exceed arena.min on every axis")
    for k, sh in enumerate(get(s, "static", path, list)):
        w = f"static[{k}]."
        kind = sh.get("shape") if isinstance(sh, dict) else None
        if kind == "box":
            size = get(sh, "size", path, "vec3", w)
            if not np.all(size > 0):
                raise InputError(f"{path}: '{w}size' must be positive")
            scene["boxes"].append({"center": get(sh, "center", path, "vec3", w), "size": size,
                                   "yaw": float(sh.get("yaw", 0.0) or 0.0)})
        elif kind == "cylinder":
            scene["cylinders"].append({"center": get(sh, "center", path, "vec2", w),
                                       "radius": float(get(sh, "radius", path, "number", w)),
                                       "z_min": float(get(sh, "z_min", path, "number", w)),
                                       "z_max": float(get(sh, "z_max", path, "number", w))})
        else:
            warn(f"{path}: static[{k}] has shape {kind!r}, which this script cannot draw; it is left out "
                 "of the figures and of the static distance")
    for src in s.get("sources", []) or []:
        for k, sh in enumerate(src.get("shapes", []) if isinstance(src, dict) else []):
            if isinstance(sh, dict) and sh.get("shape") == "moving_sphere":
                w = f"sources[{src.get('name', '?')}].shapes[{k}]."
                pts = get(sh, "waypoints", path, list, w)
                try:
                    pts = np.asarray(pts, dtype=float).reshape(-1, 3)
                except ValueError:
                    raise InputError(f"{path}: '{w}waypoints' must be a list of [x, y, z]")
                scene["spheres"].append({"radius": float(get(sh, "radius", path, "number", w)),
                                         "speed": float(get(sh, "speed", path, "number", w)),
                                         "loop": bool(sh.get("loop", False)), "waypoints": pts})
    for k, o in enumerate(s.get("openings", []) or []):
        w = f"openings[{k}]."
        scene["openings"].append({"tag": str(o.get("tag", "")), "center": get(o, "center", path, "vec3", w),
                                  "normal": get(o, "normal", path, "vec3", w),
                                  "width_axis": get(o, "width_axis", path, "vec3", w),
                                  "width": float(get(o, "width", path, "number", w)),
                                  "height": float(get(o, "height", path, "number", w))})
    groups = get(s, "groups", path, list)
    if not groups:
        raise InputError(f"{path}: 'groups' is empty")
    for k, g in enumerate(groups):
        w = f"groups[{k}]."
        scene["groups"].append({"name": str(get(g, "name", path, str, w)),
                                "goal": get(g, "goal", path, "vec3", w),
                                "start": get(g, "start", path, "vec3", w),
                                "controller": str(g.get("controller", "?"))})
    return scene


def load_trajectory(path):
    """trajectory.csv -> dict(t [T], p [T, N, 3], ids [N], group [N] names)."""
    if not os.path.isfile(path):
        partial = path + ".partial"
        hint = " (only trajectory.csv.partial exists: the run did not finish)" if os.path.exists(partial) else ""
        raise InputError(f"{path}: missing (trajectory written by gibbsflock run){hint}")
    need = ["t", "group", "id", "px", "py", "pz"]
    t, gname, rid, xyz = [], [], [], []
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise InputError(f"{path}: empty file (no header)")
            col = {name.strip(): i for i, name in enumerate(header)}
            missing = [c for c in need if c not in col]
            if missing:
                raise InputError(f"{path}: header lacks column(s) {', '.join(missing)} (header: {','.join(header)})")
            it, ig, ii, ix, iy, iz = (col[c] for c in need)
            width = len(header)
            for line, row in enumerate(reader, start=2):
                if not row:
                    continue
                if len(row) != width:
                    raise InputError(f"{path}:{line}: {len(row)} fields, the header has {width}")
                try:
                    t.append(float(row[it]))
                    rid.append(int(row[ii]))
                    xyz.append((float(row[ix]), float(row[iy]), float(row[iz])))
                except ValueError as e:
                    raise InputError(f"{path}:{line}: {e}")
                gname.append(row[ig])
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read: {e}")
    if not t:
        raise InputError(f"{path}: no data rows")
    t = np.asarray(t)
    rid = np.asarray(rid)
    times, ti = np.unique(t, return_inverse=True)
    ids, ii = np.unique(rid, return_inverse=True)
    count = np.zeros((len(times), len(ids)), dtype=int)
    np.add.at(count, (ti, ii), 1)
    if not np.all(count == 1):
        k, n = np.argwhere(count != 1)[0]
        raise InputError(f"{path}: robot {ids[n]} has {count[k, n]} rows at t = {times[k]:g} (expected one row "
                         "per robot per recorded step)")
    p = np.full((len(times), len(ids), 3), np.nan)
    p[ti, ii] = np.asarray(xyz)
    group = [None] * len(ids)
    for n, g in zip(ii, gname):
        if group[n] is None:
            group[n] = g
        elif group[n] != g:
            raise InputError(f"{path}: robot {ids[n]} appears in groups '{group[n]}' and '{g}'")
    if len(times) < 2:
        raise InputError(f"{path}: only one recorded time step, nothing to plot over time")
    return {"t": times, "p": p, "ids": ids, "group": group}


def load_reference(path):
    """reference_<group>.csv -> [T, 3] positions, or None (with a warning) when absent."""
    if not os.path.isfile(path):
        warn(f"{path}: missing, the reference path is not drawn")
        return None
    try:
        data = np.genfromtxt(path, delimiter=",", names=True)
        return np.column_stack([data["px"], data["py"], data["pz"]]).reshape(-1, 3)
    except (ValueError, OSError, KeyError, IndexError, TypeError) as e:
        raise InputError(f"{path}: not a valid reference table (t,px,py,pz,vx,vy,vz): {e}")


class Run:
    """One run folder, with the distances the figures need."""

    def __init__(self, folder, label=None, need_metrics=True):
        self.dir = folder
        if not os.path.isdir(folder):
            raise InputError(f"{folder}: run folder does not exist")
        status = os.path.join(folder, "status.json")
        if os.path.isfile(status):
            st = load_json(status, "run status")
            if st.get("status") != "complete":
                raise InputError(f"{status}: the run is not complete (status '{st.get('status')}'"
                                 + (f": {st['error']}" if st.get("error") else "") + ")")
        self.scene = load_scene(os.path.join(folder, "scene.json"))
        self.metrics = load_json(os.path.join(folder, "metrics.json"), "run metrics") if need_metrics else None
        self.traj = load_trajectory(os.path.join(folder, "trajectory.csv"))
        names = [g["name"] for g in self.scene["groups"]]
        unknown = sorted(set(self.traj["group"]) - set(names))
        if unknown:
            raise InputError(f"{folder}: trajectory.csv has group(s) {', '.join(unknown)} that scene.json does not "
                             "list: the files do not belong to the same run")
        self.groups = [g for g in names if g in set(self.traj["group"])]
        self.refs = {g: load_reference(os.path.join(folder, f"reference_{g}.csv")) for g in self.groups}
        if label is None:
            ctrls = sorted({g["controller"] for g in self.scene["groups"]})
            label = ctrls[0] if len(ctrls) == 1 else " + ".join(ctrls)
        self.label = label
        self.seed = self.metrics.get("seed") if self.metrics else None
        self._distances = None

    def thresholds(self):
        """Collision thresholds [m]: from metrics.json when there, else 2 r_c, r_c, 2 r_c."""
        rc = self.scene["robot_radius"]
        th = {"inter_robot": 2 * rc, "static": rc, "dynamic": 2 * rc}
        col = (self.metrics or {}).get("collisions", {})
        for rule in th:
            v = opt_number(col.get(rule, {}).get("threshold")) if isinstance(col.get(rule), dict) else None
            if v is not None:
                th[rule] = v
        return th

    def distances(self):
        if self._distances is None:
            self._distances = compute_distances(self.traj, self.scene)
        return self._distances


# ----------------------------------------------------------------------------- geometry


def box_signed_distance(p, center, size, yaw):
    """Signed distance [m] from points p [..., 3] to a yawed box's surface (negative inside)."""
    d = p - center
    c, s = math.cos(yaw), math.sin(yaw)
    q = np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1], d[..., 2]], axis=-1)
    q = np.abs(q) - 0.5 * size
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    inside = np.minimum(q.max(axis=-1), 0.0)
    return outside + inside


def cylinder_signed_distance(p, center, radius, z_min, z_max):
    """Signed distance [m] from points p [..., 3] to a vertical solid cylinder's surface."""
    dr = np.hypot(p[..., 0] - center[0], p[..., 1] - center[1]) - radius
    dz = np.maximum(z_min - p[..., 2], p[..., 2] - z_max)
    outside = np.hypot(np.maximum(dr, 0.0), np.maximum(dz, 0.0))
    inside = np.minimum(np.maximum(dr, dz), 0.0)
    return outside + inside


def sphere_positions(sphere, t):
    """Centre [T, 3] of a moving sphere at times t: constant speed along its waypoints (looping or stopping)."""
    pts = sphere["waypoints"]
    if sphere["loop"]:
        pts = np.vstack([pts, pts[:1]])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    length = cum[-1]
    s = sphere["speed"] * np.maximum(t, 0.0)
    s = np.mod(s, length) if (sphere["loop"] and length > 0) else np.clip(s, 0.0, length)
    return np.column_stack([np.interp(s, cum, pts[:, a]) for a in range(3)])


def compute_distances(traj, scene):
    """Per robot and time: nearest same-group neighbour, static clearance, nearest other-group robot,
    nearest moving-sphere centre (all [T, N], metres, NaN where undefined)."""
    p = traj["p"]
    T, N, _ = p.shape
    group = np.asarray(traj["group"])
    diff = p[:, :, None, :] - p[:, None, :, :]
    dist = np.linalg.norm(diff, axis=-1)  # [T, N, N]
    same = group[:, None] == group[None, :]
    eye = np.eye(N, dtype=bool)
    with np.errstate(invalid="ignore"):
        nn = np.where(same & ~eye, dist, np.inf).min(axis=2)
        other = np.where(~same, dist, np.inf).min(axis=2)
    nn[~np.isfinite(nn)] = np.nan
    other[~np.isfinite(other)] = np.nan
    static = np.full((T, N), np.inf)
    for b in scene["boxes"]:
        static = np.minimum(static, box_signed_distance(p, b["center"], b["size"], b["yaw"]))
    for c in scene["cylinders"]:
        static = np.minimum(static, cylinder_signed_distance(p, c["center"], c["radius"], c["z_min"], c["z_max"]))
    static[~np.isfinite(static)] = np.nan
    spheres = []
    for sp in scene["spheres"]:
        centre = sphere_positions(sp, traj["t"])
        spheres.append((sp["radius"], np.linalg.norm(p - centre[:, None, :], axis=-1)))
    return {"nn": nn, "static": static, "other": other, "spheres": spheres}


# ----------------------------------------------------------------------------- drawing helpers


def colour_of(name, fallback_index):
    if mcolors.is_color_like(name) and not name.replace(".", "").isdigit():
        return name
    return plt.get_cmap("tab10")(fallback_index % 10)


def controller_colours(labels):
    cmap = plt.get_cmap("tab10")
    return {lab: cmap(k % 10) for k, lab in enumerate(labels)}


def save(fig, out_dir, name, written):
    for ext in ("png", "svg"):
        path = os.path.join(out_dir, f"{name}.{ext}")
        try:
            fig.savefig(path, dpi=DPI)
        except OSError as e:
            plt.close(fig)
            raise OutputError(f"{path}: cannot write: {e}")
        written.append(path)
    plt.close(fig)


def box_faces(center, size, yaw):
    h = 0.5 * size
    corners = np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    v = corners @ rot.T + center
    idx = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [v[list(f)] for f in idx]


def cylinder_faces(center, radius, z_min, z_max, n=24):
    a = np.linspace(0, 2 * np.pi, n + 1)
    x, y = center[0] + radius * np.cos(a), center[1] + radius * np.sin(a)
    return [np.array([[x[k], y[k], z_min], [x[k + 1], y[k + 1], z_min], [x[k + 1], y[k + 1], z_max],
                      [x[k], y[k], z_max]]) for k in range(n)]


def group_colours(run):
    return {g: colour_of(g, k) for k, g in enumerate(g["name"] for g in run.scene["groups"])}


def draw_scene(ax, run, gcol):
    sc = run.scene
    faces = [f for b in sc["boxes"] for f in box_faces(b["center"], b["size"], b["yaw"])]
    if faces:
        ax.add_collection3d(Poly3DCollection(faces, facecolor=(0.5, 0.5, 0.56, 0.14),
                                             edgecolor=(0.3, 0.3, 0.36, 0.45), linewidths=0.35))
    faces = [f for c in sc["cylinders"] for f in cylinder_faces(c["center"], c["radius"], c["z_min"], c["z_max"])]
    if faces:
        ax.add_collection3d(Poly3DCollection(faces, facecolor=(0.3, 0.3, 0.3, 0.30), edgecolor="none"))
    for k, o in enumerate(sc["openings"]):
        n = o["normal"] / (np.linalg.norm(o["normal"]) or 1.0)
        w = o["width_axis"] / (np.linalg.norm(o["width_axis"]) or 1.0)
        h = np.cross(n, w)
        h = h / (np.linalg.norm(h) or 1.0)
        c = o["center"]
        pts = np.array([c + sw * 0.5 * o["width"] * w + sh * 0.5 * o["height"] * h
                        for sw, sh in ((-1, -1), (1, -1), (1, 1), (-1, 1), (-1, -1))])
        col = gcol.get(o["tag"], colour_of(o["tag"], k + 3))
        ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=col, lw=2.2, alpha=0.9)
    for sp in sc["spheres"]:
        wp = np.vstack([sp["waypoints"], sp["waypoints"][:1]]) if sp["loop"] else sp["waypoints"]
        ax.plot(wp[:, 0], wp[:, 1], wp[:, 2], color="k", ls=":", lw=1.0)
        ax.scatter(*wp[0], s=60, color="k", alpha=0.4)


def view_limits(run):
    """Arena bounds, grown to the trajectories but by at most half the arena on each side."""
    lo, hi = run.scene["arena_min"].copy(), run.scene["arena_max"].copy()
    ext = hi - lo
    p = run.traj["p"].reshape(-1, 3)
    with np.errstate(invalid="ignore"):
        plo, phi = np.nanmin(p, axis=0), np.nanmax(p, axis=0)
    lo = np.maximum(np.minimum(lo, plo), lo - 0.5 * ext)
    hi = np.minimum(np.maximum(hi, phi), hi + 0.5 * ext)
    return lo, hi


def decimation_index(T):
    step = max(1, int(math.ceil(T / MAX_PATH_POINTS)))
    idx = np.arange(0, T, step)
    return idx if idx[-1] == T - 1 else np.append(idx, T - 1)


# ----------------------------------------------------------------------------- figures


def fig_trajectories(runs, out_dir, written, title_note):
    """Rows: the paper's two views; columns: one per controller (first seed)."""
    cols = len(runs)
    all_nn = np.concatenate([r.distances()["nn"].ravel() for r in runs])
    all_nn = all_nn[np.isfinite(all_nn)]
    # Colour range: up to the 98th percentile, but at most twice the median so that one scattered
    # controller does not wash out the others (longer distances saturate: the colour bar's arrow).
    # The lower end reaches below the collision threshold 2 r_c so that it is always on the scale.
    th = runs[0].thresholds()["inter_robot"]
    if all_nn.size:
        vmax = min(float(np.percentile(all_nn, 98)), 2.0 * float(np.median(all_nn)))
        vmin = max(0.0, min(float(np.percentile(all_nn, 1)), th) - 0.05)
    else:
        vmin, vmax = 0.0, 1.0
    vmax = max(vmax, th + 0.05, vmin + 1e-3)
    norm = mcolors.Normalize(vmin=vmin, vmax=vmax)
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad((0.6, 0.6, 0.6))
    panel = max(5.6, 7.6 / cols)  # inches per column
    width = panel * cols + 1.2
    fig = plt.figure(figsize=(width, 9.0))
    gs = fig.add_gridspec(2, cols + 2, width_ratios=[panel] * cols + [0.3, 0.22], left=0.01, right=1 - 0.75 / width,
                          top=0.85,
                          bottom=0.07, wspace=0.04, hspace=0.12)
    for c, run in enumerate(runs):
        lo, hi = view_limits(run)
        ext = hi - lo
        aspect = np.maximum(ext, 0.22 * ext.max())  # equal scale, with thin axes lifted to stay readable
        gcol = group_colours(run)
        p, d = run.traj["p"], run.distances()["nn"]
        idx = decimation_index(p.shape[0])
        pd, dd = p[idx], d[idx]
        segs = np.stack([pd[:-1], pd[1:]], axis=2)  # [T-1, N, 2, 3]
        vals = dd[:-1]
        segs = segs.transpose(1, 0, 2, 3).reshape(-1, 2, 3)
        vals = vals.T.reshape(-1)
        inside = np.all((segs >= lo - 1e-9) & (segs <= hi + 1e-9), axis=(1, 2)) & np.all(np.isfinite(segs), axis=(1, 2))
        segs, vals = segs[inside], vals[inside]
        for r, (az, el) in enumerate(PAPER_VIEWS):
            ax = fig.add_subplot(gs[r, c], projection="3d")
            ax.set_box_aspect(tuple(aspect), zoom=1.3)
            draw_scene(ax, run, gcol)
            lc = Line3DCollection(segs, cmap=cmap, norm=norm, linewidths=1.3)
            lc.set_array(np.ma.masked_invalid(vals))
            ax.add_collection3d(lc)
            for g in run.groups:
                members = [k for k, name in enumerate(run.traj["group"]) if name == g]
                start = p[0, members]
                ax.scatter(start[:, 0], start[:, 1], start[:, 2], s=22, color=gcol[g], edgecolor="k",
                           linewidths=0.6, depthshade=False, zorder=5)
                goal = next(x["goal"] for x in run.scene["groups"] if x["name"] == g)
                ax.scatter([goal[0]], [goal[1]], [goal[2]], s=150, marker="*", color=gcol[g], edgecolor="k",
                           linewidths=0.7, depthshade=False, zorder=5)
                ref = run.refs.get(g)
                if ref is not None and len(ref):
                    ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], color=gcol[g], ls="--", lw=0.8, alpha=0.8)
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_zlim(lo[2], hi[2])
            ax.view_init(elev=el, azim=az - 90.0)
            ax.set_xlabel("x [m]", labelpad=6)
            ax.set_ylabel("y [m]", labelpad=2)
            ax.set_zlabel("z [m]", labelpad=0)
            ax.tick_params(labelsize=7, pad=0)
            ax.set_title(f"{run.label}\nview az {az:g}\u00b0, el {el:g}\u00b0", fontsize=10, pad=0)
    cax = fig.add_subplot(gs[:, cols + 1])
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, cax=cax, extend="both" if vmin > 0 else "max")
    cb.set_label("distance to nearest same-group neighbour [m]")
    if vmin <= th <= vmax:
        cb.ax.axhline(th, color="red", ls="--", lw=1.5)
        cb.ax.text(1.6, th, " 2r$_c$", color="red", va="center", fontsize=8, transform=cb.ax.get_yaxis_transform())
    handles = [Line2D([], [], color=gcol, lw=3, label=f"group {g} (door frames in its colour)")
               for g, gcol in group_colours(runs[0]).items()]
    handles += [Line2D([], [], ls="none", marker="o", color="w", markeredgecolor="k", label="robot start"),
                Line2D([], [], ls="none", marker="*", markersize=11, color="w", markeredgecolor="k",
                       label="group goal"),
                Line2D([], [], ls="--", color="k", lw=0.8, label="reference path")]
    fig.legend(handles=handles, loc="upper center", ncol=len(handles) if cols > 1 else 3, fontsize=8,
               frameon=False, bbox_to_anchor=(0.47, 0.925))
    fig.suptitle(f"3-D trajectories{title_note}\npath colour = distance to the nearest same-group neighbour "
                 "(translucent: walls and pillars)", fontsize=12, y=0.99)
    save(fig, out_dir, "fig_trajectories", written)


METRIC_PANELS = [
    # key, title, unit, scale, threshold rule
    ("t_cal_avg", "computation time per step $t_{cal}^{avg}$", "ms", 1e3, None),
    ("r_dev", "deviation from the reference $r_{dev}$", "m", 1.0, None),
    ("u_avg", "mean control input $u^{avg}$", "m/s$^2$", 1.0, None),
    ("L_avg", "mean trajectory length $L$", "m", 1.0, None),
    ("r_static_min", "min. distance to static obstacles $r_{static}^{min}$", "m", 1.0, "static"),
    ("r_dynamic_min", "min. distance to dynamic obstacles $r_{dynamic}^{min}$", "m", 1.0, "dynamic"),
]


def time_unit(values):
    """A readable unit for a computation time [s]: (name, scale)."""
    finite = [v for v in values if v is not None and v > 0]
    top = max(finite) if finite else 1.0
    if top >= 1.0:
        return "s", 1.0
    if top >= 1e-3:
        return "ms", 1e3
    return "\u00b5s", 1e6


def fig_metrics(labels, mean, std, extra, thresholds, out_dir, written, title):
    """Bars per controller; mean[label][metric], std[label][metric] (None allowed; no std: no error bars)."""
    ccol = controller_colours(labels)
    fig, axes = plt.subplots(2, 3, figsize=(max(11.0, 1.45 * len(labels) * 3 + 1.5), 8.0))
    x = np.arange(len(labels))
    for ax, (key, ttl, unit, scale, rule) in zip(axes.ravel(), METRIC_PANELS):
        vals = [opt_number(mean[lab].get(key)) for lab in labels]
        if key == "t_cal_avg":
            unit, scale = time_unit(vals)
        errs = [opt_number(std[lab].get(key)) if std.get(lab) else None for lab in labels]
        v = np.array([np.nan if a is None else a * scale for a in vals])
        e = np.array([0.0 if a is None else a * scale for a in errs])
        has_std = any(a is not None for a in errs)
        ax.bar(x, np.nan_to_num(v), width=0.6, yerr=np.where(np.isfinite(v), e, 0.0) if has_std else None,
               capsize=4,
               color=[ccol[lab] for lab in labels], edgecolor="k", linewidth=0.6,
               error_kw={"elinewidth": 1.0})
        finite = v[np.isfinite(v)]
        logscale = key == "t_cal_avg" and finite.size > 1 and finite.min() > 0 and finite.max() / finite.min() > 30
        if logscale:
            ax.set_yscale("log")
            ax.set_ylim(finite.min() / 2.0, (finite + e[np.isfinite(v)]).max() * 3.0)
        if rule is not None and thresholds.get(rule) is not None:
            th = thresholds[rule]
            ax.axhline(th, color="red", ls="--", lw=1.2,
                       label=f"safety threshold {th:.2f} m ({'r$_c$' if rule == 'static' else '2r$_c$'})")
            ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
        for k in range(len(labels)):
            if not np.isfinite(v[k]):
                ax.text(x[k], finite.min() / 1.8 if logscale else 0.0, "n/a", ha="center", va="bottom", fontsize=8,
                        color="0.3")
                continue
            below = v[k] < 0
            ax.annotate(f"{v[k]:.3g}", (x[k], v[k] - e[k] if below else v[k] + e[k]), textcoords="offset points",
                        xytext=(0, -2 if below else 2), ha="center", va="top" if below else "bottom", fontsize=7)
        if not logscale:
            hi = np.nanmax(np.concatenate([finite + e[np.isfinite(v)], [0.0]])) if finite.size else 1.0
            lo = min(0.0, float(np.nanmin(finite - e[np.isfinite(v)]))) if finite.size else 0.0
            if rule is not None and thresholds.get(rule) is not None:
                hi = max(hi, thresholds[rule])
            hi = hi if hi > 0 else 1.0
            ax.set_ylim(lo - 0.12 * (hi - lo) if lo < 0 else 0.0, hi + 0.2 * (hi - lo))
        ax.set_title(ttl, fontsize=10)
        ax.set_ylabel(f"{key} [{unit}]" + (" (log)" if logscale else ""))
        ax.set_xticks(x)
        ax.set_xlim(-0.6 if len(labels) > 1 else -0.9, len(labels) - 0.4 if len(labels) > 1 else 0.9)
        ax.set_xticklabels([f"{lab}\n{extra.get(lab, '')}" for lab in labels], fontsize=8,
                           rotation=0 if len(labels) <= 3 else 20)
        ax.grid(axis="y", alpha=0.3)
        ax.set_axisbelow(True)
    fig.suptitle(title, fontsize=12)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    save(fig, out_dir, "fig_metrics", written)


def robust_top(series, threshold):
    data = np.concatenate([s[np.isfinite(s)] for s in series] + [np.array([threshold])])
    top = float(data.max()) * 1.05
    return min(top, max(1.5, 4.0 * threshold))


def fig_min_distances(runs, out_dir, written, title_note):
    ccol = controller_colours([r.label for r in runs])
    th = runs[0].thresholds()
    rc = runs[0].scene["robot_radius"]
    any_other = any(np.isfinite(r.distances()["other"]).any() for r in runs)
    any_sphere = any(r.distances()["spheres"] for r in runs)
    rows = [("nn", "robot\u2013robot, same group", "inter_robot", "2r$_c$"),
            ("static", "robot\u2013static obstacle (surface)", "static", "r$_c$"),
            ("other", "robot\u2013robot of another group (dynamic)", "dynamic", "2r$_c$")]
    if any_sphere:
        rows.append(("spheres", "robot\u2013moving sphere (centres)", None, None))
    fig, axes = plt.subplots(len(rows), 1, figsize=(13, 2.6 * len(rows) + 1.0), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for ax, (key, what, rule, sym) in zip(axes, rows):
        curves, labels = [], []
        for run in runs:
            d = run.distances()
            if key == "spheres":
                if not d["spheres"]:
                    continue
                m = np.nanmin(np.stack([s for _, s in d["spheres"]]), axis=(0, 2))
            else:
                with np.errstate(invalid="ignore"):
                    arr = d[key]
                    m = np.where(np.all(np.isnan(arr), axis=1), np.nan,
                                 np.nanmin(np.where(np.isnan(arr), np.inf, arr), axis=1))
            curves.append(m)
            labels.append(run.label)
            lows = m[np.isfinite(m)]
            lab = f"{run.label} (min {lows.min():.3f} m)" if lows.size else f"{run.label} (none)"
            ax.plot(run.traj["t"], m, color=ccol[run.label], lw=1.2, label=lab)
        if rule is not None:
            thv = th[rule]
            ax.axhline(thv, color="red", ls="--", lw=1.2, label=f"threshold {sym} = {thv:.2f} m")
        else:
            thv = 2 * rc
            radii = sorted({r_b for run in runs for r_b, _ in run.distances()["spheres"]})
            for r_b in radii:
                ax.axhline(rc + r_b, color="red", ls="--", lw=1.2,
                           label=f"threshold r$_c$ + r$_\\beta$ = {rc + r_b:.2f} m")
            thv = rc + (max(radii) if radii else rc)
        if key == "other" and not any_other:
            ax.text(0.5, 0.5, "no robots of another group", transform=ax.transAxes, ha="center", color="0.4")
        top = robust_top(curves, thv) if curves else 1.0
        above = [lab for lab, c in zip(labels, curves) if np.isfinite(c).any() and np.nanmin(c) > top]
        if above:
            ax.text(0.01, 0.95, f"above the axis all the time: {', '.join(above)}", transform=ax.transAxes,
                    ha="left", va="top", fontsize=8, color="0.3",
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8})
        ax.set_ylim(min(0.0, min([np.nanmin(c) for c in curves if np.isfinite(c).any()] or [0.0]) * 1.1), top)
        ax.set_ylabel("min. distance [m]")
        ax.set_title(f"minimum distance {what}", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    axes[-1].set_xlabel("time t [s]")
    t0 = min(r.traj["t"][0] for r in runs)
    t1 = max(r.traj["t"][-1] for r in runs)
    axes[-1].set_xlim(t0, t1)
    fig.suptitle(f"Minimum distances over time{title_note}\n(minimum over all robots at each time; values above "
                 "the top of an axis are clipped)", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save(fig, out_dir, "fig_min_distances", written)


def parameter_label(sweep, path):
    param = str(sweep.get("parameter", "parameter"))
    unit = sweep.get("unit")
    short = param.split(".")[-1]
    if unit is None:
        if short in ("count", "robots_per_group", "n") or "robots" in param:
            return f"robots per group [-]  ({param})" if short != "robots per group" else "robots per group [-]"
        unit = "-" if short.startswith("k_") or short.startswith("n_") else "as in the scene file"
    return f"{short} [{unit}]" + (f"  ({param})" if short != param else "")


def sweep_thresholds(sweep, path):
    """Collision thresholds for the sweep's distance panel: sweep.json 'thresholds' {rule: m}, else the
    collisions.*.threshold of the first run folder a result lists under 'runs' (if any)."""
    if isinstance(sweep.get("thresholds"), dict):
        return {k: v for k, v in sweep["thresholds"].items() if opt_number(v) is not None}
    base = os.path.dirname(os.path.abspath(path))
    for r in sweep.get("results", []):
        for run in (r.get("runs") or []) if isinstance(r, dict) else []:
            d = run.get("dir") if isinstance(run, dict) else None
            if not isinstance(d, str):
                continue
            m = load_json(os.path.join(d if os.path.isabs(d) else os.path.join(base, d), "metrics.json"),
                         f"run metrics listed in {path}")
            col = m.get("collisions", {})
            return {k: col[k]["threshold"] for k in ("static", "dynamic", "inter_robot")
                    if isinstance(col.get(k), dict) and opt_number(col[k].get("threshold")) is not None}
    return {}


def fig_sweep(path, out_dir, written):
    sweep = load_json(path, "parameter sweep")
    if sweep.get("kind", "sweep") != "sweep":
        raise InputError(f"{path}: 'kind' is {sweep.get('kind')!r}, expected 'sweep'")
    results = get(sweep, "results", path, list)
    if not results:
        raise InputError(f"{path}: 'results' is empty, nothing to plot")
    xs, means, stds, cand, iters = [], [], [], [], []
    for k, r in enumerate(results):
        if not isinstance(r, dict) or "value" not in r:
            raise InputError(f"{path}: results[{k}] lacks 'value'")
        xs.append(r["value"])
        means.append(get(r, "mean", path, dict, f"results[{k}]."))
        stds.append(r.get("std") if isinstance(r.get("std"), dict) else {})
        for part, dct in (("mean", means[-1]), ("std", stds[-1])):
            for key, v in dct.items():
                if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                    raise InputError(f"{path}: 'results[{k}].{part}.{key}' must be a number or null, got {v!r}")
        cand.append(opt_number(r.get("candidates_per_robot_step")))
        iters.append(opt_number(r.get("iterations_per_robot_step")))
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in xs)
    if numeric:
        order = np.argsort(np.asarray(xs, dtype=float))
        x = np.asarray(xs, dtype=float)[order]
    else:
        order = np.arange(len(xs))
        x = np.arange(len(xs), dtype=float)
    xlabel = parameter_label(sweep, path)

    def series(key, scale=1.0):
        m = np.array([np.nan if opt_number(means[i].get(key)) is None else opt_number(means[i].get(key)) * scale
                      for i in order])
        s = np.array([0.0 if opt_number(stds[i].get(key)) is None else opt_number(stds[i].get(key)) * scale
                      for i in order])
        return m, s

    if all(np.isnan(series(k)[0]).all() for k in ("t_cal_avg", "r_dev")) and all(c is None for c in cand):
        raise InputError(f"{path}: no t_cal_avg, r_dev or candidates_per_robot_step values to plot")
    extra_keys = [k for k in ("u_avg", "L_avg") if not np.isnan(series(k)[0]).all()]
    dist_keys = [k for k in ("r_static_min", "r_dynamic_min", "r_inter_min") if not np.isnan(series(k)[0]).all()]
    nrows = 2 if (extra_keys or dist_keys) else 1
    fig, axes = plt.subplots(nrows, 3, figsize=(14, 4.2 * nrows + 0.6), squeeze=False)

    def errplot(ax, key, scale, colour, label=None):
        m, s = series(key, scale)
        ax.errorbar(x, m, yerr=s, color=colour, marker="o", capsize=3, lw=1.5, label=label)
        return m

    panels = [(axes[0, 0], "t_cal_avg", 1e3, "computation time per step $t_{cal}^{avg}$", "t_cal_avg [ms]"),
              (axes[0, 1], "r_dev", 1.0, "deviation from the reference $r_{dev}$", "r_dev [m]")]
    for ax, key, scale, ttl, yl in panels:
        m = errplot(ax, key, scale, "tab:blue")
        if np.isnan(m).all():
            ax.text(0.5, 0.5, f"no {key} values", transform=ax.transAxes, ha="center", color="0.4")
        ax.set_title(ttl, fontsize=10)
        ax.set_ylabel(yl)
    ax = axes[0, 2]
    c = np.array([np.nan if cand[i] is None else cand[i] for i in order])
    ax.plot(x, c, color="tab:green", marker="s", lw=1.5, label="candidates")
    ax.set_ylabel("candidates per robot-step [-]", color="tab:green")
    ax.set_title("control candidates evaluated (and mean-field iterations)", fontsize=10)
    it = np.array([np.nan if iters[i] is None else iters[i] for i in order])
    if np.isfinite(it).any():
        ax2 = ax.twinx()
        ax2.plot(x, it, color="tab:purple", marker="^", ls="--", lw=1.2, label="iterations")
        ax2.set_ylabel("iterations per robot-step [-]", color="tab:purple")
        ax2.set_ylim(bottom=0)
    ax.set_ylim(bottom=0)
    if nrows == 2:
        for ax, key in zip(axes[1, :2], extra_keys + [None] * 2):
            if key is None:
                ax.axis("off")
                continue
            unit = "m/s$^2$" if key == "u_avg" else "m"
            errplot(ax, key, 1.0, "tab:orange")
            ax.set_title({"u_avg": "mean control input $u^{avg}$", "L_avg": "mean trajectory length $L$"}[key],
                         fontsize=10)
            ax.set_ylabel(f"{key} [{unit}]")
        ax = axes[1, 2]
        if dist_keys:
            for key, col in zip(dist_keys, ("tab:brown", "tab:red", "tab:cyan")):
                errplot(ax, key, 1.0, col, label=key)
            th = sweep_thresholds(sweep, path)
            styles = {"static": ("tab:brown", "r$_c$"), "dynamic": ("tab:red", "2r$_c$"),
                      "inter_robot": ("tab:cyan", "2r$_c$")}
            for rule, v in sorted(th.items()):
                if rule in styles and opt_number(v) is not None:
                    colour, sym = styles[rule]
                    ax.axhline(v, ls="--", lw=1.0, color=colour, alpha=0.8,
                               label=f"{rule} threshold {sym} = {v:.2f} m")
            ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
            ax.legend(fontsize=7, loc="best")
            ax.set_title("minimum distances", fontsize=10)
            ax.set_ylabel("min. distance [m]")
        else:
            ax.axis("off")
    for ax in axes.ravel():
        if not ax.axison:
            continue
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        if not numeric:
            ax.set_xticks(x)
            ax.set_xticklabels([str(xs[i]) for i in order])
    fig.suptitle(f"Sweep of {sweep.get('parameter', 'parameter')}"
                 + (f" \u2014 scene {sweep['scene']}" if sweep.get("scene") else "")
                 + " (mean \u00b1 std over seeds)", fontsize=12)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    save(fig, out_dir, "fig_sweep", written)


# ----------------------------------------------------------------------------- folders


def run_metric_values(m, path):
    overall = get(m, "overall", path, dict)
    vals = {k: overall.get(k) for k in ("r_dev", "u_avg", "u_avg_applied", "L_avg", "r_static_min",
                                        "r_dynamic_min", "r_inter_min")}
    vals["t_cal_avg"] = get(m, "timing", path, dict).get("t_cal_avg")
    return vals


def plot_run(folder, out_dir, written):
    run = Run(folder)
    path = os.path.join(folder, "metrics.json")
    label = run.label
    note = f" \u2014 scene {run.metrics.get('scene', '?')}, {label}, seed {run.seed}"
    fig_trajectories([run], out_dir, written, note)
    events = run.metrics.get("collision_events")
    extra = {label: f"success: {'yes' if run.metrics.get('success') else 'no'}\ncollision events: {events}"}
    fig_metrics([label], {label: run_metric_values(run.metrics, path)}, {}, extra, run.thresholds(), out_dir,
                written, f"Performance \u2014 scene {run.metrics.get('scene', '?')}, seed {run.seed} (single run)")
    fig_min_distances([run], out_dir, written, note)


def plot_comparison(folder, out_dir, written):
    path = os.path.join(folder, "comparison.json")
    cmp_ = load_json(path, "comparison written by gibbsflock compare")
    labels = get(cmp_, "controllers", path, list)
    results = get(cmp_, "results", path, dict)
    if not labels:
        raise InputError(f"{path}: 'controllers' is empty, nothing to plot")
    runs, mean, std, extra = [], {}, {}, {}
    for lab in labels:
        res = get(results, lab, path, dict, "results.")
        rlist = get(res, "runs", path, list, f"results.{lab}.")
        if not rlist or not isinstance(rlist[0], dict) or "dir" not in rlist[0]:
            raise InputError(f"{path}: 'results.{lab}.runs' must list at least one {{seed, dir}}")
        seeds = cmp_.get("seeds") if isinstance(cmp_.get("seeds"), list) else []
        first = next((r for r in rlist if isinstance(r, dict) and seeds and r.get("seed") == seeds[0]), rlist[0])
        d = first.get("dir")
        if not isinstance(d, str) or not d:
            raise InputError(f"{path}: 'results.{lab}.runs[].dir' must be a folder name, got {d!r}")
        runs.append(Run(d if os.path.isabs(d) else os.path.join(folder, d), label=lab))
        mean[lab] = get(res, "mean", path, dict, f"results.{lab}.")
        std[lab] = res.get("std") if isinstance(res.get("std"), dict) else {}
        for part in ("mean", "std"):
            for k, v in (mean[lab] if part == "mean" else std[lab]).items():
                if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                    raise InputError(f"{path}: 'results.{lab}.{part}.{k}' must be a number or null, got {v!r}")
        sr = opt_number(res.get("success_rate"))
        ev = res.get("collision_events")
        ev_total = sum(v for v in ev.values() if isinstance(v, (int, float))) if isinstance(ev, dict) else None
        extra[lab] = "\n".join(x for x in (f"success {sr * 100:.0f}%" if sr is not None else "",
                                             f"{ev_total:g} collision events" if ev_total is not None else "") if x)
    seeds = cmp_.get("seeds", [])
    scene = cmp_.get("scene", "?")
    seed_note = f"seeds {', '.join(str(s) for s in seeds)}" if seeds else "all seeds"
    fseed = runs[0].seed
    note = f" \u2014 scene {scene}, first seed{'' if fseed is None else f' ({fseed})'}"
    fig_trajectories(runs, out_dir, written, note)
    fig_metrics(labels, mean, std, extra, runs[0].thresholds(), out_dir, written,
                f"Performance comparison \u2014 scene {scene}, mean \u00b1 std over {seed_note}")
    fig_min_distances(runs, out_dir, written, note)


def plot_plan(folder, out_dir, written):
    """A plan folder (gibbsflock plan): every group's reference over the obstacles, top view and 3-D."""
    scene = load_scene(os.path.join(folder, "scene.json"))
    plan = load_json(os.path.join(folder, "plan.json"), "plan summary written by gibbsflock plan")

    class _Scene:
        pass
    holder = _Scene()
    holder.scene = scene
    gcol = group_colours(holder)
    refs = {}
    for g in plan:
        r = load_reference(os.path.join(folder, f"reference_{g}.csv"))
        if r is None:
            raise InputError(f"{folder}: reference_{g}.csv is missing")
        refs[g] = r
    fig = plt.figure(figsize=(13, 5.2))
    ax = fig.add_subplot(1, 2, 1)
    for b in scene["boxes"]:
        c, sz, yaw = np.asarray(b["center"]), np.asarray(b["size"]), float(b["yaw"])
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]) * 0.5 * sz[:2]
        rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
        xy = corners @ rot.T + c[:2]
        ax.fill(xy[:, 0], xy[:, 1], color=(0.5, 0.5, 0.56, 0.35), lw=0.5, ec=(0.3, 0.3, 0.36))
    for cy in scene["cylinders"]:
        ax.add_patch(plt.Circle(cy["center"][:2], cy["radius"], color=(0.3, 0.3, 0.3, 0.6)))
    for k, o in enumerate(scene["openings"]):
        w = o["width_axis"] / (np.linalg.norm(o["width_axis"]) or 1.0)
        a, b = o["center"] - 0.5 * o["width"] * w, o["center"] + 0.5 * o["width"] * w
        ax.plot([a[0], b[0]], [a[1], b[1]], color=gcol.get(o["tag"], colour_of(o["tag"], k + 3)), lw=4, alpha=0.9)
    for g, r in refs.items():
        info = plan[g]
        ax.plot(r[:, 0], r[:, 1], color=gcol.get(g), lw=1.8,
                label=f"{g}: {info.get('reference', '?')}, {info.get('length', float('nan')):.2f} m, "
                      f"built in {info.get('build_seconds', float('nan')):.2f} s")
        ax.scatter(r[0, 0], r[0, 1], color=gcol.get(g), marker="o", s=40)
        ax.scatter(r[-1, 0], r[-1, 1], color=gcol.get(g), marker="*", s=120)
    lo, hi = scene["arena_min"], scene["arena_max"]
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("References, top view (openings coloured by tag)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=8)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    draw_scene(ax3, holder, gcol)
    for g, r in refs.items():
        ax3.plot(r[:, 0], r[:, 1], r[:, 2], color=gcol.get(g), lw=1.8)
    ax3.set_xlim(lo[0], hi[0])
    ax3.set_ylim(lo[1], hi[1])
    ax3.set_zlim(lo[2], hi[2])
    ax3.set_box_aspect(tuple(np.maximum(hi - lo, 0.22 * np.max(hi - lo))))
    ax3.view_init(elev=42, azim=-135 - 90)
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("References, 3-D (az -135°, el 42°)")
    fig.suptitle("Planned references")
    fig.tight_layout()
    save(fig, out_dir, "fig_plan", written)


def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0],
                                 epilog="Writes fig_*.png and fig_*.svg. Exit codes: 0 done, 2 invalid input, "
                                        "3 matplotlib/numpy missing, 5 output folder unusable.")
    ap.add_argument("results_dir", help="a run, comparison or sweep folder")
    ap.add_argument("--out", help="folder for the figures (default: RESULTS_DIR)")
    ap.add_argument("--quiet", action="store_true", help="do not list the files written")
    args = ap.parse_args(argv)
    folder = args.results_dir
    out_dir = args.out or folder
    written = []
    try:
        if not os.path.isdir(folder):
            raise InputError(f"{folder}: not a folder")
        has_sweep = os.path.isfile(os.path.join(folder, "sweep.json"))
        has_cmp = os.path.isfile(os.path.join(folder, "comparison.json"))
        run_files = [f for f in ("trajectory.csv", "trajectory.csv.partial", "metrics.json", "scene.json")
                     if os.path.exists(os.path.join(folder, f))]
        has_plan = os.path.isfile(os.path.join(folder, "plan.json"))
        if not (has_sweep or has_cmp or run_files or has_plan):
            raise InputError(f"{folder}: nothing to plot (no comparison.json, sweep.json, or run files "
                             "trajectory.csv / scene.json / metrics.json)")
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as e:
            raise OutputError(f"{out_dir}: cannot create the output folder: {e}")
        if not os.access(out_dir, os.W_OK):
            raise OutputError(f"{out_dir}: output folder is not writable")
        if has_plan and not os.path.exists(os.path.join(folder, "trajectory.csv")):
            plot_plan(folder, out_dir, written)
        else:
            if has_sweep:
                fig_sweep(os.path.join(folder, "sweep.json"), out_dir, written)
            if has_cmp:
                plot_comparison(folder, out_dir, written)
            elif run_files:
                plot_run(folder, out_dir, written)
    except InputError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return EXIT_INPUT
    except OutputError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return EXIT_OUTPUT
    if not written:  # every branch above writes or raises; keep the guarantee explicit
        sys.stderr.write(f"{PROG}: error: {folder}: no figure was produced\n")
        return EXIT_INPUT
    if not args.quiet:
        for p in written:
            print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
