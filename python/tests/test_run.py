"""gibbsflock.run against the command line: the same trajectory number for number and the same
metrics; the arrays' shapes and dtypes; Result.write; compare; plugins."""
import json

import numpy as np
import pytest

import gibbsflock
from conftest import DOORS, read_trajectory_csv, run_cli, without_timing


@pytest.fixture(scope="module")
def doors_seed2(tmp_path_factory):
    """`gibbsflock run scenarios/doors.yaml --seed 2` and gibbsflock.run on the same scene."""
    out = tmp_path_factory.mktemp("cli") / "doors"
    run_cli("run", DOORS, "--seed", 2, "--out", out, "--quiet", "--threads", 1)
    result = gibbsflock.run(gibbsflock.load_scene(DOORS, seed=2))
    return out, result


def test_trajectory_equals_the_command_lines_csv(doors_seed2):
    out, result = doors_seed2
    header, rows = read_trajectory_csv(out / "trajectory.csv")
    assert header[:3] == ["t", "group", "id"]
    tr = result.trajectory
    steps, robots = tr["p"].shape[:2]
    assert len(rows) == steps * robots
    for k, (t, group, rid, numbers) in enumerate(rows):
        s, i = divmod(k, robots)
        assert t == tr["t"][s]
        assert group == tr["group"][i] and rid == tr["id"][i]
        ours = [*tr["p"][s, i], *tr["v"][s, i], *tr["u_cmd"][s, i], *tr["u"][s, i]]
        # The CSV writes -0 as 0: compare what it prints, exactly (tolerance 0).
        assert numbers == [x + 0.0 for x in ours], f"row {k + 2} of trajectory.csv"


def test_metrics_equal_the_command_lines(doors_seed2):
    out, result = doors_seed2
    cli = json.loads((out / "metrics.json").read_text())
    assert without_timing(result.metrics) == without_timing(cli)
    assert result.success == cli["success"]
    assert result.metrics["seed"] == 2 and result.metrics["scene"] == "doors"


def test_shapes_and_dtypes(doors_seed2):
    _, result = doors_seed2
    tr = result.trajectory
    steps = result.metrics["steps"] // 1 + 1  # record_every 1: every step and the final state
    robots = 8
    assert tr["t"].shape == (steps,) and tr["t"].dtype == np.float64
    for key in ("p", "v", "u_cmd", "u"):
        assert tr[key].shape == (steps, robots, 3), key
        assert tr[key].dtype == np.float64, key
        assert not tr[key].flags.writeable, key
    assert tr["id"].shape == (robots,) and tr["id"].dtype == np.int64
    assert list(tr["id"]) == list(range(robots))
    assert tr["group"].shape == (robots,) and tr["group"].dtype.kind == "U"
    assert list(tr["group"]) == ["purple"] * 4 + ["orange"] * 4
    assert tr["t"][1] == 0.05 and tr["t"][-1] == pytest.approx(80.0)
    # The final state has no command.
    assert not tr["u_cmd"][-1].any() and not tr["u"][-1].any()


def test_arrays_outlive_the_result(short_scene):
    p = gibbsflock.run(gibbsflock.load_scene(short_scene())).trajectory["p"]
    expected = p.copy()
    for _ in range(3):
        gibbsflock.run(gibbsflock.load_scene(short_scene()))
    assert np.array_equal(p, expected)


def test_write_gives_the_command_lines_folder(short_scene, tmp_path):
    scene_file = short_scene()
    result = gibbsflock.run(gibbsflock.load_scene(scene_file, seed=3))
    folder = result.write(tmp_path / "written")
    run_cli("run", scene_file, "--seed", 3, "--out", tmp_path / "cli", "--quiet", "--threads", 1)
    for name in ("trajectory.csv", "distances.csv", "config.yaml", "scene.json", "reference_purple.csv",
                 "status.json"):
        assert (tmp_path / "written" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    written = json.loads((tmp_path / "written" / "metrics.json").read_text())
    assert without_timing(written) == without_timing(result.metrics)
    assert folder == str(tmp_path / "written")
    with pytest.raises(gibbsflock.OutputError, match="already exists; pass --force"):
        result.write(tmp_path / "cli")


def test_overrides_and_controller_as_the_command_line(short_scene, tmp_path):
    scene_file = short_scene()
    sets = {"groups.*.controller.sampler.k_u": 0.3, "time.duration": 1.5}
    scene = gibbsflock.load_scene(scene_file, controller="grf_paper", overrides=sets, seed=4)
    run_cli("run", scene_file, "--controller", "grf_paper", "--set", "groups.*.controller.sampler.k_u=0.3",
            "--set", "time.duration=1.5", "--seed", 4, "--out", tmp_path / "cli", "--quiet", "--threads", 1)
    assert scene.config == (tmp_path / "cli" / "config.yaml").read_text()
    as_texts = gibbsflock.load_scene(scene_file, controller="grf_paper",
                                     overrides=["groups.*.controller.sampler.k_u=0.3", "time.duration=1.5"], seed=4)
    assert as_texts.config == scene.config
    result = gibbsflock.run(scene)
    assert result.metrics["steps"] == 30
    cli = json.loads((tmp_path / "cli" / "metrics.json").read_text())
    assert without_timing(result.metrics) == without_timing(cli)


def test_threads_give_the_same_trajectory(short_scene):
    scene = gibbsflock.load_scene(short_scene())
    one, two = gibbsflock.run(scene, threads=1), gibbsflock.run(scene, threads=2)
    for key in ("p", "v", "u_cmd", "u"):
        assert np.array_equal(one.trajectory[key], two.trajectory[key]), key


def test_compare_gives_the_command_lines_comparison(short_scene, tmp_path):
    scene_file = short_scene()
    scene = gibbsflock.load_scene(scene_file)
    ours = gibbsflock.compare(scene, ["grf_heuristic", "apf_heuristic"], seeds=[1, 2], threads=2)
    run_cli("compare", scene_file, "--controllers", "grf_heuristic,apf_heuristic", "--seeds", "1,2",
            "--out", tmp_path / "cli", "--quiet", "--no-figures", "--threads", 1)
    cli = json.loads((tmp_path / "cli" / "comparison.json").read_text())
    assert ours["controllers"] == cli["controllers"] and ours["seeds"] == cli["seeds"]
    assert ours["metrics"] == cli["metrics"]
    for c in cli["controllers"]:
        mine, theirs = ours["results"][c], cli["results"][c]
        assert mine["success_rate"] == theirs["success_rate"]
        assert mine["collision_events"] == theirs["collision_events"]
        for name in cli["metrics"]:
            if name == "t_cal_avg":
                continue  # wall time
            assert mine["mean"][name] == theirs["mean"][name], (c, name)
            assert mine["std"][name] == theirs["std"][name], (c, name)
        assert [m["seed"] for m in mine["metrics"]] == [1, 2]


def test_plugins_lists_what_the_command_line_finds():
    types = {(p["kind"], p["type"]) for p in gibbsflock.plugins()}
    _, listing, _ = run_cli("plugins")
    for kind, name in [("controller", "grf_predictive"), ("energy", "inter_robot"), ("obstacle", "door_walls")]:
        assert (kind, name) in types
        assert f"{kind} {name} - " in listing
    assert ("controller", "external") in types  # the module's own plugin
    grf = next(p for p in gibbsflock.plugins() if p["type"] == "grf_predictive")
    assert "sampler" in [q["name"] for q in grf["parameters"]]


def test_ctrl_c_ends_a_run_as_it_ends_the_command_lines(tmp_path):
    import os
    import signal
    import threading
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    scene = gibbsflock.load_scene(DOORS, overrides={"time.duration": 4000})  # far longer than the wait
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt, match="interrupted after [0-9]+ steps"):
            gibbsflock.run(scene, out=tmp_path / "out")
    finally:
        timer.join()
        signal.signal(signal.SIGINT, previous)
    status = json.loads((tmp_path / "out" / "status.json").read_text())
    assert status["status"] == "interrupted" and status["step"] % 64 == 1
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_compare_with_a_folder_writes_the_command_lines_files(short_scene, tmp_path):
    scene = gibbsflock.load_scene(short_scene())
    ours = gibbsflock.compare(scene, "apf_heuristic", seeds=[3], out=tmp_path / "cmp")
    written = json.loads((tmp_path / "cmp" / "comparison.json").read_text())
    assert (tmp_path / "cmp" / "comparison.md").exists()
    assert (tmp_path / "cmp" / "apf_heuristic-seed3" / "trajectory.csv").exists()
    run = written["results"]["apf_heuristic"]["runs"][0]
    assert run["dir"] == ours["results"]["apf_heuristic"]["runs"][0]["dir"] == "apf_heuristic-seed3"
    assert run["r_dev"] == ours["results"]["apf_heuristic"]["runs"][0]["r_dev"]
    with pytest.raises(gibbsflock.OutputError, match="already exists"):
        gibbsflock.compare(scene, "apf_heuristic", seeds=[3], out=tmp_path / "cmp")
