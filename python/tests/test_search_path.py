"""The module imported from the build tree finds that build tree's plugins by itself, with
GIBBSFLOCK_PLUGIN_PATH unset: the executable is python3, which is not of the build tree."""
import os
import subprocess
import sys

from conftest import DOORS

SCRIPT = f"""
import gibbsflock
found = {{(p["kind"], p["type"]) for p in gibbsflock.plugins()}}
assert ("controller", "grf_predictive") in found, sorted(found)
scene = gibbsflock.load_scene({str(DOORS)!r}, overrides={{"time.duration": "0.5"}})
print(gibbsflock.run(scene).metrics["steps"])
"""


def test_the_build_trees_plugins_without_gibbsflock_plugin_path():
    env = {k: v for k, v in os.environ.items() if k != "GIBBSFLOCK_PLUGIN_PATH"}
    p = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "10"
