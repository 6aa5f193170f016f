# A controller on percepts built in Python (as vehicles/testing.h's PerceptBuilder).
import math

import pytest

import vehicles
from conftest import config

# The e-puck's eight sensor axes (rad, counter-clockwise from forward), as in epuck.json.
YAWS = [-0.2967, -0.8727, -1.5708, -2.618, 2.618, 1.5708, 0.8727, 0.2967]


def stimulus(bearing, strength):
    return [strength * max(0.0, math.cos(y - bearing)) for y in YAWS]


def test_fear_turns_away_from_a_light_on_its_left():
    c = vehicles.Controller.from_file(config("vehicles", "fear_2a.json"))
    assert c.sensor_groups == ["light"]
    d = c.step({"groups": {"light": {"yaw_rad": YAWS, "values": stimulus(math.pi / 2, 0.5)}},
                "time_s": 0.0})
    assert d["winner"] == "fear"
    assert d["left"] > d["right"]  # the left wheel, nearer the light, faster: turns right
    assert d["activation"] == pytest.approx(0.5)
    # the arithmetic of the built-in: gain 3 times the mean of each side's readings
    left = [v for v, y in zip(stimulus(math.pi / 2, 0.5), YAWS) if math.sin(y) > 0]
    assert d["left"] == pytest.approx(min(1.0, 3.0 * sum(left) / len(left)))
    nothing = c.step({"groups": {"light": {"yaw_rad": YAWS, "values": [0.0] * 8}}})
    assert nothing["winner"] is None and nothing["activation"] == 0.0


def test_a_state_machine_on_messages():
    c = vehicles.Controller.from_file(config("mobbing", "controller.json"))
    groups = {g: {"yaw_rad": YAWS, "values": [0.0] * 8} for g in c.sensor_groups}
    first = c.step({"groups": groups, "time_s": 0.0})
    assert first["state"]
    later = c.step({"groups": groups, "inbox": ["must mob"], "time_s": 0.032, "tick": 1})
    assert later["state"] != first["state"] or later["transitions"] == []


def test_a_percept_without_the_group_is_a_percept_error():
    c = vehicles.Controller.from_file(config("vehicles", "fear_2a.json"))
    with pytest.raises(vehicles.PerceptError):
        c.step({"groups": {}})


def test_one_behaviour_alone():
    b = vehicles.behavior({"type": "fear", "gain": 3.0})
    d = b.step({"groups": {"light": {"yaw_rad": YAWS, "values": stimulus(math.pi / 2, 0.5)}}})
    c = vehicles.Controller.from_file(config("vehicles", "fear_2a.json"))
    e = c.step({"groups": {"light": {"yaw_rad": YAWS, "values": stimulus(math.pi / 2, 0.5)}}})
    assert (d["left"], d["right"], d["activation"]) == (e["left"], e["right"], e["activation"])
    assert d["winner"] == "b"
    with pytest.raises(vehicles.ConfigError) as caught:
        vehicles.behavior({"type": "fear", "gain": 300})
    assert caught.value.pointer == "/behaviors/b/gain"
