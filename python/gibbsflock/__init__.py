"""gibbsflock from Python: load a scene, run it in memory, step it from outside.

    import gibbsflock
    scene = gibbsflock.load_scene("scenarios/doors.yaml", seed=2)
    result = gibbsflock.run(scene)
    print(result.metrics["overall"]["r_dev"], result.trajectory["p"].shape)

The compiled core (gibbsflock._core) is the C++ library the command line uses: the same scene
and seed give the same numbers. Errors are ConfigError (bad input, exit 2 of the command line),
PluginError (a plugin library that cannot be loaded), RunError (a fault during a run, exit 4) and
OutputError (a result folder, exit 5), all gibbsflock.Error, carrying the message the command
line prints after "error: ". docs/python.md is the reference.
"""
import json
import math
import numbers

from ._core import (ConfigError, Error, OutputError, PluginError, RunError, Scene, plugin_directories,
                    plugins)
from . import _core

__all__ = ["load_scene", "run", "compare", "plugins", "plugin_directories", "Simulation", "Scene", "Result",
           "Error", "ConfigError", "PluginError", "RunError", "OutputError"]

_MAX_SEED = 2**63 - 1


def _yaml_value(value):
    """An override's value as YAML text: strings as written (the command line's VALUE), numbers
    so that they read back to the same double, lists and mappings as JSON (which is YAML)."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        if not math.isfinite(value):
            raise ConfigError(f"--set: {value!r} is not a finite number")
        return repr(float(value))
    return json.dumps(value)


def _override_pairs(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [(str(path), _yaml_value(value)) for path, value in overrides.items()]
    if isinstance(overrides, str):
        raise ConfigError("overrides: expected a dict {PATH: VALUE} or a list of 'PATH=VALUE' texts, not one text")
    return [_core._parse_override(text) for text in overrides]


def _checked_seed(seed):
    """A seed as the command line takes it: a whole number from 0 to 2^63 - 1 (not a bool, a float or a text)."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= seed <= _MAX_SEED:
        raise ConfigError(f"--seed: expected one seed, a whole number from 0 to {_MAX_SEED}, got {seed!r}")
    return int(seed)


def load_scene(path, controller=None, overrides=None, seed=None):
    """Loads a scene as `gibbsflock run PATH [--controller C] [--set PATH=VALUE ...] [--seed S]`
    does: presets substituted, overrides applied in order, validated. `overrides` is a dict
    {PATH: VALUE} (or a list of "PATH=VALUE" texts). Raises ConfigError."""
    if seed is not None:
        seed = _checked_seed(seed)
    return _core._load_scene(str(path), controller or "", _override_pairs(overrides), seed)


class Result:
    """A finished run: `metrics` (metrics.json as a dict), `trajectory` (numpy arrays: t (steps,),
    p, v, u_cmd, u (steps, robots, 3), group and id (robots,), robots in trajectory.csv's order),
    `success`, and `write(folder)`."""

    def __init__(self, scene, threads, metrics_json, success, trajectory, folder):
        self.scene = scene
        self.metrics_json = metrics_json
        self.metrics = json.loads(metrics_json)
        self.success = success
        self.trajectory = trajectory
        self.folder = folder or None
        self._threads = threads

    def write(self, folder, force=False):
        """Writes the usual result folder (config.yaml, scene.json, reference_*.csv,
        trajectory.csv, distances.csv, metrics.json, status.json) by running the scene again
        with a folder sink: runs are deterministic, so every number is this result's; only the
        timing fields of metrics.json are the new run's. Returns the folder."""
        if self.folder and not force and str(folder) == self.folder:
            return self.folder
        _core._run(self.scene, self._threads, str(folder), force)
        return str(folder)

    def __repr__(self):
        steps = self.trajectory["t"].shape[0]
        return f"<gibbsflock.Result {self.scene.name} seed {self.scene.seed}: success {self.success}, {steps} rows>"


def run(scene, threads=1, out=None, force=False):
    """Runs the scene in memory and returns a Result; with `out`, also writes its result folder
    (as `gibbsflock run --out`). The GIL is released while it runs. Raises RunError (a fault),
    OutputError (the folder), KeyboardInterrupt (Ctrl-C)."""
    metrics_json, success, trajectory, folder = _core._run(scene, threads, "" if out is None else str(out), force)
    return Result(scene, threads, metrics_json, success, trajectory, folder)


def _mean_std(values):
    """comparison.json's mean and sample standard deviation (None when no run measured it)."""
    if not values:
        return None, None
    mean = sum(values) / len(values)
    if len(values) < 2:
        return mean, 0.0
    return mean, math.sqrt(sum((x - mean) * (x - mean) for x in values) / (len(values) - 1))


def _controller_summary(runs, seeds, folders):
    names = _core._summary_metrics()
    row = {"runs": [], "mean": {}, "std": {}, "collision_events": {}, "success_rate": 0.0, "metrics": []}
    for seed, (metrics_json, success, summary, _), folder in zip(seeds, runs, folders):
        entry = {"seed": seed, "dir": folder, "success": success}
        entry.update({name: (v if math.isfinite(v) else None) for name, v in summary})
        row["runs"].append(entry)
        metrics = json.loads(metrics_json)
        row["metrics"].append(metrics)
        for rule, c in metrics["collisions"].items():
            row["collision_events"][rule] = row["collision_events"].get(rule, 0) + c["events"]
    for name in names:
        values = [r[name] for r in row["runs"] if r[name] is not None]
        row["mean"][name], row["std"][name] = _mean_std(values)
    row["success_rate"] = sum(1 for r in row["runs"] if r["success"]) / len(row["runs"])
    return row


def compare(scene, controllers, seeds=(1,), threads=1, out=None, force=False):
    """Runs every controller preset on the scene for every seed (`threads` runs in parallel, each
    single-threaded) and returns comparison.json's content as a dict: scene, seeds, controllers,
    metrics, results[controller] = {runs, mean, std, collision_events, success_rate}, and beside
    comparison.json's keys each controller's full `metrics` per seed. With `out`, also writes
    the folders and comparison.json/.md of `gibbsflock compare --out`."""
    controllers = [controllers] if isinstance(controllers, str) else list(controllers)
    seeds = [_checked_seed(s) for s in seeds]
    rows = _core._compare(scene, controllers, seeds, threads, "" if out is None else str(out), force)
    results = {}
    for controller, runs in zip(controllers, rows):
        folders = [f"{controller}-seed{s}" if out is not None else None for s in seeds]
        results[controller] = _controller_summary(runs, seeds, folders)
    return {"scene": scene.name, "seeds": seeds, "controllers": controllers, "metrics": _core._summary_metrics(),
            "results": results}


class Simulation(_core.Simulation):
    """A scene stepped from Python: step(n), state(), t, reset(seed), metrics(); the commands of
    groups whose controller is `external` come from set_commands(group, u) before each step, and
    observation(i) gives what robot i's controller would see."""

    def reset(self, seed=None):
        """Back to t = 0 with the scene's seed, or `seed` (checked as load_scene checks it)."""
        super().reset(None if seed is None else _checked_seed(seed))

    def metrics(self):
        """metrics.json of the finished run as a dict (after the last step)."""
        return json.loads(self._metrics())
