# Changing a world between steps from Python: a world changed before its first step steps bit for
# bit as the scenario written with the change; a refused change is a ValueError and changes
# nothing.
import json

import numpy as np
import pytest
import vehicles

from conftest import config


def first_fit(attempt, candidates):
    for c in candidates:
        try:
            attempt(*c)
            return c
        except ValueError:
            pass
    raise AssertionError("no candidate fits")


def test_changed_world_equals_changed_scenario(tmp_path):
    scenario = vehicles.load_scenario(config("mobbing", "world.json"), seed=7, duration_s=10)
    world = vehicles.World(scenario)
    x0, y0, yaw0 = world.poses[0]
    pose = first_fit(lambda x, y, yaw: world.set_pose(0, x, y, yaw),
                     [(x0 + d, y0 - d, yaw0 + 1.0) for d in (0.05, -0.05, 0.1, -0.1)])
    world.move_light(0, 0.2, 0.8)
    box = first_fit(lambda x: world.add_box(x, 0.93, 0.08, 0.04, yaw_rad=0.3),
                    [(x / 10,) for x in range(1, 10)])
    assert world.lights[0]["x_m"] == 0.2 and world.lights[0]["y_m"] == 0.8
    assert len(world.boxes) == len(scenario.to_json()["boxes"]) + 1

    document = scenario.to_json()
    document["robots"][0].update(x_m=pose[0], y_m=pose[1], yaw_rad=pose[2])
    document["lights"][0].update(x_m=0.2, y_m=0.8)
    document["boxes"].append({"x_m": box[0], "y_m": 0.93, "yaw_rad": 0.3, "size_x_m": 0.08,
                              "size_y_m": 0.04, "height_m": 0.1})
    written = tmp_path / "changed.json"
    written.write_text(json.dumps(document))
    built = vehicles.World(vehicles.load_scenario(str(written)))

    world.step(300)
    built.step(300)
    assert np.array_equal(world.poses, built.poses)
    assert world.states == built.states
    assert world.boxes == built.boxes


def test_refused_changes():
    scenario = vehicles.load_scenario(config("mobbing", "world.json"), seed=7, duration_s=10)
    world = vehicles.World(scenario)
    before = world.poses.copy()
    other = before[1]
    with pytest.raises(ValueError, match="overlaps"):
        world.set_pose(0, other[0], other[1], 0.0)
    with pytest.raises(ValueError, match="no robot"):
        world.set_pose(99, 0.5, 0.5, 0.0)
    with pytest.raises(ValueError, match="overlaps robot"):
        world.add_box(other[0], other[1], 0.1, 0.1)
    with pytest.raises(ValueError, match="inside the arena"):
        world.add_box(0.99, 0.5, 0.1, 0.1)
    with pytest.raises(ValueError, match="no light"):
        world.move_light(3, 0.1, 0.1)
    assert np.array_equal(world.poses, before)

    # It then steps as an untouched world.
    untouched = vehicles.World(scenario)
    world.step(200)
    untouched.step(200)
    assert np.array_equal(world.poses, untouched.poses)


def test_light_moved_mid_run_is_seen():
    scenario = vehicles.load_scenario(config("mobbing", "world.json"), seed=3, duration_s=10)
    a, b = vehicles.World(scenario), vehicles.World(scenario)
    a.step(150)
    b.step(150)
    a.move_light(0, 0.5, 0.5)
    a.step(1)
    b.step(1)
    assert not np.array_equal(a.sensors("light"), b.sensors("light"))
