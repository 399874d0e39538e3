"""Bad input raises the named exception carrying the message the command line prints after
"error: " (and exits with: ConfigError 2, PluginError 3, RunError 4, OutputError 5)."""
import os
from pathlib import Path

import pytest

import gibbsflock
from conftest import SOURCE, run_cli

CATALOGUE = SOURCE / "tests" / "bad_inputs"
TEST_PLUGINS = Path(os.environ.get("GIBBSFLOCK_PLUGIN_PATH", "")).parent / "test_plugins"


def cli_error(tmp_path, *args):
    """The command line's exit code and its error message (the text after "error: "; a line
    before it may say which plugin library it loads)."""
    code, _, err = run_cli(*args, check=False)
    errors = [line[len("error: "):] for line in err.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1, err
    return code, errors[0]


def as_the_cli_searches(message):
    """The module also searches its own plugins folder (the `external` controller): an error
    that lists the folders searched names it last, where the command line's list ends."""
    own = gibbsflock.plugin_directories()[-1]
    assert own.endswith("/gibbsflock/plugins")
    return message.replace(" " + own, "").replace(", " + own, "")


def catalogue_case(tmp_path, name):
    """A case of the bad-input catalogue with its {test_plugins} filled in."""
    text = (CATALOGUE / name).read_text().replace("{test_plugins}", str(TEST_PLUGINS))
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("case", ["unknown_key.yaml", "wrong_type.yaml", "unknown_plugin_type.yaml",
                                  "start_inside_obstacle.yaml", "yaml_syntax.yaml", "unknown_preset.yaml"])
def test_a_bad_scene_raises_config_error_with_the_cli_message(tmp_path, case):
    scene = catalogue_case(tmp_path, case)
    code, message = cli_error(tmp_path, "run", scene, "--out", tmp_path / "out", "--quiet")
    assert code == 2
    with pytest.raises(gibbsflock.ConfigError) as e:
        gibbsflock.run(gibbsflock.load_scene(scene))
    assert as_the_cli_searches(str(e.value)) == message
    assert isinstance(e.value, gibbsflock.Error)


def test_a_bad_override_raises_config_error_with_the_cli_message(tmp_path, short_scene):
    scene = short_scene()
    code, message = cli_error(tmp_path, "run", scene, "--set", "groups.purple.count=many", "--quiet",
                              "--out", tmp_path / "out")
    assert code == 2
    with pytest.raises(gibbsflock.ConfigError) as e:
        gibbsflock.load_scene(scene, overrides={"groups.purple.count": "many"})
    assert str(e.value) == message
    code, message = cli_error(tmp_path, "run", scene, "--controller", "grf_heuristik", "--quiet",
                              "--out", tmp_path / "out")
    with pytest.raises(gibbsflock.ConfigError) as e:
        gibbsflock.load_scene(scene, controller="grf_heuristik")
    assert str(e.value) == message and "did you mean 'grf_heuristic'" in message


def test_a_missing_file_raises_config_error(tmp_path):
    missing = tmp_path / "nowhere.yaml"
    code, message = cli_error(tmp_path, "run", missing, "--quiet", "--out", tmp_path / "out")
    with pytest.raises(gibbsflock.ConfigError) as e:
        gibbsflock.load_scene(missing)
    assert code == 2 and str(e.value) == message


def test_a_plugin_that_cannot_load_raises_plugin_error(tmp_path):
    scene = catalogue_case(tmp_path, "library_wrong_abi.yaml")
    code, message = cli_error(tmp_path, "run", scene, "--out", tmp_path / "out", "--quiet")
    assert code == 3 and "ABI version" in message
    with pytest.raises(gibbsflock.PluginError) as e:
        gibbsflock.load_scene(scene)
    assert str(e.value) == message


def test_a_fault_during_the_run_raises_run_error(tmp_path, short_scene):
    library = TEST_PLUGINS / "libgibbsflock_nan_controller.so"
    controller = f"{{type: faulty_controller, library: {library}, mode: throw, from_step: 4}}"
    scene = short_scene()
    code, message = cli_error(tmp_path, "run", scene, "--set", f"groups.orange.controller={controller}",
                              "--out", tmp_path / "out", "--quiet", "--threads", 1)
    assert code == 4 and "deliberate failure" in message and "step 4" in message
    with pytest.raises(gibbsflock.RunError) as e:
        gibbsflock.run(gibbsflock.load_scene(scene, overrides={"groups.orange.controller": controller}))
    assert str(e.value) == message
    sim = gibbsflock.Simulation(gibbsflock.load_scene(scene, overrides={"groups.orange.controller": controller}))
    sim.step(4)
    with pytest.raises(gibbsflock.RunError) as e:
        sim.step()
    assert str(e.value) == message


def test_an_existing_folder_raises_output_error(tmp_path, short_scene):
    scene = short_scene()
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "keep.txt").write_text("x")
    code, message = cli_error(tmp_path, "run", scene, "--out", tmp_path / "out", "--quiet")
    assert code == 5
    with pytest.raises(gibbsflock.OutputError) as e:
        gibbsflock.run(gibbsflock.load_scene(scene), out=tmp_path / "out")
    assert str(e.value) == message


def test_bad_arguments_are_refused(short_scene):
    scene = gibbsflock.load_scene(short_scene())
    with pytest.raises(gibbsflock.ConfigError, match="threads: expected a whole number of at least 1"):
        gibbsflock.run(scene, threads=0)
    with pytest.raises(gibbsflock.ConfigError, match="--seed: expected one seed"):
        gibbsflock.load_scene(short_scene(), seed=-1)
    sim = gibbsflock.Simulation(scene)
    for seed in (2.7, True, "3", -1):  # never rounded or parsed: compare and reset take seeds as load_scene does
        with pytest.raises(gibbsflock.ConfigError, match="--seed: expected one seed"):
            gibbsflock.compare(scene, "apf_heuristic", seeds=[seed])
        with pytest.raises(gibbsflock.ConfigError, match="--seed: expected one seed"):
            sim.reset(seed)
    with pytest.raises(gibbsflock.ConfigError, match="overrides: expected a dict"):
        gibbsflock.load_scene(short_scene(), overrides="time.dt=0.1")
    with pytest.raises(gibbsflock.ConfigError, match="--set time.dt: expected PATH=VALUE"):
        gibbsflock.load_scene(short_scene(), overrides=["time.dt"])
