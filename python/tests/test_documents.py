# Documents and their errors: validate, load_scenario and ConfigError, as the command line says.
import json
import os

import pytest

import vehicles
from conftest import config


def test_validate_prints_what_the_command_prints(cli):
    for path in (config("mobbing", "world.json"), config("vehicles", "fear_2a.json"),
                 config("mobbing", "experiment.json")):
        assert vehicles.validate(path) + "\n" == cli("validate", path).stdout


def test_config_error_has_the_command_lines_text_and_fields(cli, tmp_path):
    with open(config("examples", "braitenberg_2a.json")) as f:
        document = json.load(f)
    document["dt_s"] = -1
    document["robot"] = config("robots", "epuck.json")
    document["vehicle"] = config("vehicles", "fear_2a.json")
    path = str(tmp_path / "bad.json")
    with open(path, "w") as f:
        json.dump(document, f)
    with pytest.raises(vehicles.ConfigError) as caught:
        vehicles.validate(path)
    error = caught.value
    assert isinstance(error, ValueError)
    assert error.file == path
    assert error.pointer == "/dt_s"
    assert error.expected and error.found
    done = cli("validate", path, check=False)
    assert done.returncode == 1
    assert str(error) + "\n" == done.stderr
    with pytest.raises(vehicles.ConfigError) as again:
        vehicles.load_scenario(path)
    assert again.value.pointer == "/dt_s"


def test_missing_file_is_a_config_error():
    with pytest.raises(vehicles.ConfigError):
        vehicles.load_scenario("/nonexistent/world.json")


def test_load_scenario_overrides():
    s = vehicles.load_scenario(config("mobbing", "world.json"), seed=5, duration_s=2.0)
    assert s.seed == 5
    assert s.duration_s == 2.0
    assert s.robot_count == 10
    assert s.steps == 63  # llround(62.5), as `vehicles run` counts them
    assert s.arena == (1.0, 1.0)
    assert len(s.to_json()["robots"]) == 10
    with pytest.raises(ValueError):
        vehicles.load_scenario(config("mobbing", "world.json"), duration_s=-1)


def test_schema_and_types():
    assert "fear" in vehicles.registered_types()
    assert isinstance(vehicles.schema(), dict)


def test_warnings_are_user_warnings(tmp_path, cli):
    with open(config("examples", "braitenberg_2a.json")) as f:
        document = json.load(f)
    document["dt_s"] = 2.0  # allowed, but far outside the typical range
    document["robot"] = config("robots", "epuck.json")
    document["vehicle"] = config("vehicles", "fear_2a.json")
    path = str(tmp_path / "unusual.json")
    with open(path, "w") as f:
        json.dump(document, f)
    with pytest.warns(UserWarning) as caught:
        line = vehicles.validate(path)
    done = cli("validate", path)
    assert line + "\n" == done.stdout
    assert "".join(str(w.message) + "\n" for w in caught) == done.stderr


def test_data_dir_in_the_build_tree(source):
    # (installed, it is PREFIX/share/vehicles: tests/package/check_package.py)
    assert os.path.realpath(vehicles.data_dir()) == os.path.realpath(source)
