"""What the module's tests share: the source tree, the command line built beside the module,
and running it (ctest sets GIBBSFLOCK_CLI, GIBBSFLOCK_SOURCE_DIR, PYTHONPATH and
GIBBSFLOCK_PLUGIN_PATH; python/CMakeLists.txt)."""
import csv
import json
import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("GIBBSFLOCK_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("GIBBSFLOCK_CLI", "")
DOORS = SOURCE / "scenarios" / "doors.yaml"


def run_cli(*args, check=True):
    """Runs the command line; returns (exit code, stdout, stderr)."""
    if not CLI:
        pytest.skip("GIBBSFLOCK_CLI is not set (run the tests through ctest)")
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"{CLI} {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p.returncode, p.stdout, p.stderr


def read_trajectory_csv(path):
    """trajectory.csv as rows of (t, group, id, 12 numbers), the numbers parsed as Python floats
    (the CSV prints each double in its shortest round-trip form, so this is the double itself)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, [(float(r[0]), r[1], int(r[2]), [float(x) for x in r[3:]]) for r in body]


def without_timing(metrics):
    """metrics.json without its wall-clock figures (they differ between any two runs): the
    timing block and each group's reference_build_seconds."""
    m = json.loads(json.dumps(metrics))
    del m["timing"]
    for g in m["groups"].values():
        del g["reference_build_seconds"]
    return m


def short_scene_text(duration=2.0, controller="grf_heuristic", extra=""):
    """A small two-group scene (the doors walls, one cylinder) lasting `duration` seconds."""
    return f"""name: mini
seed: 1
time: {{dt: 0.05, duration: {duration}}}
robot: {{radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}}
arena: {{min: [0, -3, 0], max: [16, 3, 3]}}
obstacles:
  - type: door_walls
    walls:
      - x: 5
        openings:
          - {{tag: purple, y: -1.5, z: 1.2, width: 1.0, height: 1.0}}
  - type: cylinders
    cylinders: [{{center: [8, 1.2], radius: 0.15}}]
groups:
  - name: purple
    count: 3
    start: [1, -1.5, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [3, -1.5, 1.2]
    reference: {{type: waypoints, speed: 0.25, points: [[1, -1.5, 1.2], [3, -1.5, 1.2]]}}
    controller: {controller}
  - name: orange
    count: 2
    start: [4, 1.5, 1.2]
    spacing: 0.421
    jitter: 0.05
    goal: [2, 1.5, 1.2]
    reference: {{type: waypoints, speed: 0.25, points: [[4, 1.5, 1.2], [2, 1.5, 1.2]]}}
    controller: {controller}
{extra}"""


@pytest.fixture
def short_scene(tmp_path):
    """Writes short_scene_text(**kw) into the test's folder and returns its path."""
    def write(name="mini.yaml", **kw):
        path = tmp_path / name
        path.write_text(short_scene_text(**kw))
        return path
    return write
