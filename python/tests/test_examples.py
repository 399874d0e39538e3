"""The scripts of examples/python run and say what they should."""
import os
import subprocess
import sys

import pytest

from conftest import SOURCE

EXAMPLES = SOURCE / "examples" / "python"


def run_example(name, *args, cwd):
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], capture_output=True, text=True,
                       cwd=cwd, env=dict(os.environ, MPLBACKEND="Agg"))
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_run_doors_plot(tmp_path):
    pytest.importorskip("matplotlib")
    out = run_example("run_doors_plot.py", tmp_path / "paths.png", cwd=tmp_path)
    assert (tmp_path / "paths.png").stat().st_size > 10000 and "wrote" in out


def test_k_u_sweep(tmp_path):
    lines = run_example("k_u_sweep.py", cwd=tmp_path).splitlines()
    assert lines[0].startswith("k_u") and [line.split()[0] for line in lines[1:]] == ["0.1", "0.2", "0.3", "0.5", "0.7"]


def test_external_apf(tmp_path):
    out = run_example("external_apf.py", cwd=tmp_path)
    assert "orange  external" in out and "purple  grf_predictive" in out
