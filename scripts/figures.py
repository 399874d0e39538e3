#!/usr/bin/python3
"""Figures for a gibbsflock result folder (a run, a comparison or a sweep).

    /usr/bin/python3 scripts/figures.py RESULTS_DIR [--out DIR] [--quiet]

RESULTS_DIR is one of
  * a RUN folder (trajectory.csv, distances.csv, scene.json, metrics.json, reference_<group>.csv),
  * a COMPARISON folder (comparison.json, <controller>/seed<N>/ run folders),
  * a SWEEP folder (sweep.json).
Every figure is written as fig_<name>.png and fig_<name>.svg into --out
(default: RESULTS_DIR):
  fig_trajectories    3-D paths from the paper's two view angles, one column per controller
  fig_metrics         the paper's performance-comparison bars (mean +- std over seeds)
  fig_min_distances   minimum robot-robot / static / dynamic distances over time (distances.csv)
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
                 "of the drawings (distances come from distances.csv)")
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


def read_robot_rows(path, values, what, blank_is_nan=False, missing_hint=""):
    """A per-robot CSV (columns t, group, id and the float columns `values`) ->
    (t [R], id [R], group names [R], values [R, len(values)]).  blank_is_nan: an empty field is NaN."""
    if not os.path.isfile(path):
        if os.path.exists(path + ".partial"):
            missing_hint = f" (only {os.path.basename(path)}.partial exists: the run did not finish)"
        raise InputError(f"{path}: missing ({what}){missing_hint}")
    need = ["t", "group", "id"] + list(values)
    t, gname, rid, vals = [], [], [], []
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
            it, ig, ii = col["t"], col["group"], col["id"]
            iv = [col[c] for c in values]
            width = len(header)
            for line, row in enumerate(reader, start=2):
                if not row:
                    continue
                if len(row) != width:
                    raise InputError(f"{path}:{line}: {len(row)} fields, the header has {width}")
                try:
                    t.append(float(row[it]))
                    rid.append(int(row[ii]))
                    vals.append([math.nan if blank_is_nan and not row[k].strip() else float(row[k]) for k in iv])
                except ValueError as e:
                    raise InputError(f"{path}:{line}: {e}")
                gname.append(row[ig])
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read: {e}")
    if not t:
        raise InputError(f"{path}: no data rows")
    return np.asarray(t), np.asarray(rid), gname, np.asarray(vals, dtype=float).reshape(len(t), len(values))


def robot_grid(path, t, rid, gname, vals):
    """Rows of read_robot_rows -> (times [T], ids [N], group [N], grid [T, N, k]); exactly one row per robot
    per recorded step, and each robot in one group."""
    times, ti = np.unique(t, return_inverse=True)
    ids, ii = np.unique(rid, return_inverse=True)
    count = np.zeros((len(times), len(ids)), dtype=int)
    np.add.at(count, (ti, ii), 1)
    if not np.all(count == 1):
        k, n = np.argwhere(count != 1)[0]
        raise InputError(f"{path}: robot {ids[n]} has {count[k, n]} rows at t = {times[k]:g} (expected one row "
                         "per robot per recorded step)")
    grid = np.full((len(times), len(ids), vals.shape[1]), np.nan)
    grid[ti, ii] = vals
    group = [None] * len(ids)
    for n, g in zip(ii, gname):
        if group[n] is None:
            group[n] = g
        elif group[n] != g:
            raise InputError(f"{path}: robot {ids[n]} appears in groups '{group[n]}' and '{g}'")
    return times, ids, group, grid


def load_trajectory(path):
    """trajectory.csv -> dict(t [T], p [T, N, 3], ids [N], group [N] names)."""
    rows = read_robot_rows(path, ["px", "py", "pz"], "trajectory written by gibbsflock run")
    times, ids, group, p = robot_grid(path, *rows)
    if len(times) < 2:
        raise InputError(f"{path}: only one recorded time step, nothing to plot over time")
    return {"t": times, "p": p, "ids": ids, "group": group}


DISTANCE_COLUMNS = {"nn": "nearest_neighbour", "static": "static_clearance", "other": "nearest_other_robot",
                    "moving": "moving_clearance"}


def load_distances(path, traj):
    """distances.csv (the host's own distances, as its safety rules judge them) -> dict of [T, N] arrays
    (metres, NaN where the host found nothing in range), keyed as DISTANCE_COLUMNS; rows must match
    trajectory.csv's recorded steps and robots."""
    rows = read_robot_rows(path, list(DISTANCE_COLUMNS.values()), "per-robot distances written by gibbsflock run",
                           blank_is_nan=True,
                           missing_hint="; a result folder written by an older gibbsflock build has none: run it "
                                        "again with the current build")
    times, ids, group, grid = robot_grid(path, *rows)
    if (len(times) != len(traj["t"]) or not np.allclose(times, traj["t"], rtol=0.0, atol=1e-9)
            or not np.array_equal(ids, traj["ids"]) or group != traj["group"]):
        raise InputError(f"{path}: its times or robots differ from trajectory.csv ({len(times)} steps x "
                         f"{len(ids)} robots against {len(traj['t'])} x {len(traj['ids'])}): the files do not "
                         "belong to the same run")
    return {key: grid[:, :, k] for k, key in enumerate(DISTANCE_COLUMNS)}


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
    """One run folder: scene, metrics, trajectory and the host's distances (distances.csv)."""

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
        self.dist = load_distances(os.path.join(folder, "distances.csv"), self.traj)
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


def nn_colour_scale(runs):
    """The path colour scale (nearest same-group neighbour, from distances.csv): up to the 98th percentile,
    but at most twice the median so that one scattered controller does not wash out the others (longer
    distances, and no neighbour within r_s, saturate: the colour bar's arrow).  The lower end reaches
    below the collision threshold 2 r_c so that it is always on the scale."""
    all_nn = np.concatenate([r.dist["nn"].ravel() for r in runs])
    all_nn = all_nn[np.isfinite(all_nn)]
    th = runs[0].thresholds()["inter_robot"]
    if all_nn.size:
        vmax = min(float(np.percentile(all_nn, 98)), 2.0 * float(np.median(all_nn)))
        vmin = max(0.0, min(float(np.percentile(all_nn, 1)), th) - 0.05)
    else:
        vmin, vmax = 0.0, 1.0
    vmax = max(vmax, th + 0.05, vmin + 1e-3)
    return mcolors.Normalize(vmin=vmin, vmax=vmax), plt.get_cmap("viridis"), th


def trajectory_segments(run, lo, hi, beyond):
    """Path segments [S, 2, 3] inside [lo, hi] and their colour values (the nearest same-group neighbour at
    the segment's start; `beyond` where there is none within r_s)."""
    p, d = run.traj["p"], run.dist["nn"]
    idx = decimation_index(p.shape[0])
    pd, dd = p[idx], np.where(np.isnan(d[idx]), beyond, d[idx])
    segs = np.stack([pd[:-1], pd[1:]], axis=2).transpose(1, 0, 2, 3).reshape(-1, 2, 3)  # per robot, in time
    vals = dd[:-1].T.reshape(-1)
    inside = (np.all((segs >= lo - 1e-9) & (segs <= hi + 1e-9), axis=(1, 2))
              & np.all(np.isfinite(segs), axis=(1, 2)))
    return segs[inside], vals[inside]


def draw_trajectory_panel(ax, run, segs, vals, cmap, norm, view):
    """One 3-D panel: the scene, the coloured paths, starts, goals and references from view (az, el)."""
    lo, hi = view_limits(run)
    ext = hi - lo
    ax.set_box_aspect(tuple(np.maximum(ext, 0.22 * ext.max())), zoom=1.3)  # equal scale, thin axes lifted
    gcol = group_colours(run)
    draw_scene(ax, run, gcol)
    lc = Line3DCollection(segs, cmap=cmap, norm=norm, linewidths=1.3)
    lc.set_array(vals)
    ax.add_collection3d(lc)
    p = run.traj["p"]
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
    az, el = view
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.view_init(elev=el, azim=az - 90.0)
    ax.set_xlabel("x [m]", labelpad=6)
    ax.set_ylabel("y [m]", labelpad=2)
    ax.set_zlabel("z [m]", labelpad=0)
    ax.tick_params(labelsize=7, pad=0)
    ax.set_title(f"{run.label}\nview az {az:g}\u00b0, el {el:g}\u00b0", fontsize=10, pad=0)


def fig_trajectories(runs, out_dir, written, title_note):
    """Rows: the paper's two views; columns: one per controller (first seed)."""
    cols = len(runs)
    norm, cmap, th = nn_colour_scale(runs)
    panel = max(5.6, 7.6 / cols)  # inches per column
    width = panel * cols + 1.2
    fig = plt.figure(figsize=(width, 9.0))
    gs = fig.add_gridspec(2, cols + 2, width_ratios=[panel] * cols + [0.3, 0.22], left=0.01, right=1 - 0.75 / width,
                          top=0.85, bottom=0.07, wspace=0.04, hspace=0.12)
    for c, run in enumerate(runs):
        segs, vals = trajectory_segments(run, *view_limits(run), beyond=2.0 * norm.vmax + 1.0)
        for r, view in enumerate(PAPER_VIEWS):
            draw_trajectory_panel(fig.add_subplot(gs[r, c], projection="3d"), run, segs, vals, cmap, norm, view)
    cax = fig.add_subplot(gs[:, cols + 1])
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, cax=cax, extend="both" if norm.vmin > 0 else "max")
    cb.set_label("distance to nearest same-group neighbour [m] (none within r$_s$: top colour)")
    if norm.vmin <= th <= norm.vmax:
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


# The rows of fig_min_distances: key in Run.dist (distances.csv), what, threshold rule, its symbol, text when
# no robot has a value.  Thresholds: metrics.json's collisions.<rule>.threshold, "moving" is r_c.
DISTANCE_ROWS = [
    ("nn", "robot\u2013robot, same group (within r$_s$)", "inter_robot", "2r$_c$",
     "no same-group neighbour within r_s"),
    ("static", "robot centre\u2013static obstacle surface (signed)", "static", "r$_c$", "no static obstacle"),
    ("other", "robot\u2013robot of another group (dynamic)", "dynamic", "2r$_c$", "no robots of another group in range"),
    ("moving", "robot centre\u2013moving obstacle surface (centre distance \u2212 obstacle radius)", "moving",
     "r$_c$", "no moving obstacle in sensing range"),
]


def min_over_robots(arr):
    """[T, N], NaN where a robot has nothing in range -> [T]: the minimum over robots (NaN: none has a value)."""
    m = np.min(np.where(np.isnan(arr), np.inf, arr), axis=1)
    return np.where(np.isinf(m), np.nan, m)


def distance_panel(ax, runs, ccol, row, threshold):
    """One panel of fig_min_distances: each run's minimum over robots against time, and the threshold."""
    key, what, _, sym, empty = row
    curves = []
    for run in runs:
        m = min_over_robots(run.dist[key])
        curves.append(m)
        lows = m[np.isfinite(m)]
        lab = f"{run.label} (min {lows.min():.3f} m)" if lows.size else f"{run.label} (none)"
        ax.plot(run.traj["t"], m, color=ccol[run.label], lw=1.2, label=lab)
    ax.axhline(threshold, color="red", ls="--", lw=1.2, label=f"threshold {sym} = {threshold:.2f} m")
    finite = [c for c in curves if np.isfinite(c).any()]
    if not finite:
        ax.text(0.5, 0.5, empty, transform=ax.transAxes, ha="center", color="0.4")
    top = robust_top(curves, threshold)
    above = [run.label for run, c in zip(runs, curves) if np.isfinite(c).any() and np.nanmin(c) > top]
    if above:
        ax.text(0.01, 0.95, f"above the axis all the time: {', '.join(above)}", transform=ax.transAxes,
                ha="left", va="top", fontsize=8, color="0.3",
                bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8})
    ax.set_ylim(min(0.0, min([np.nanmin(c) for c in finite] or [0.0]) * 1.1), top)
    ax.set_ylabel("min. distance [m]")
    ax.set_title(f"minimum distance {what}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def fig_min_distances(runs, out_dir, written, title_note):
    """Per safety rule, the minimum over robots of the host's distance (distances.csv) against time."""
    ccol = controller_colours([r.label for r in runs])
    th = dict(runs[0].thresholds(), moving=runs[0].scene["robot_radius"])
    has_moving = any(np.isfinite(r.dist["moving"]).any() or r.scene["spheres"] for r in runs)
    rows = [row for row in DISTANCE_ROWS if row[0] != "moving" or has_moving]
    fig, axes = plt.subplots(len(rows), 1, figsize=(13, 2.6 * len(rows) + 1.0), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for ax, row in zip(axes, rows):
        distance_panel(ax, runs, ccol, row, th[row[2]])
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(min(r.traj["t"][0] for r in runs), max(r.traj["t"][-1] for r in runs))
    fig.suptitle(f"Minimum distances over time{title_note}\n(minimum over all robots at each time, from "
                 "distances.csv; values above the top of an axis are clipped)", fontsize=11)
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
