# Worlds from Python: stepping, the state as NumPy arrays, events, and the same run as
# `vehicles run` bit for bit.
import json
import math
import os

import numpy as np
import pytest

import vehicles
from conftest import SOURCE, config

K = 200  # steps: 6.4 s of the mobbing world


def read_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def test_shapes_and_views():
    world = vehicles.World(vehicles.load_scenario(config("mobbing", "world.json")))
    assert world.robot_count == 10 and world.tick == 0 and world.time_s == 0.0
    poses = world.poses
    assert poses.shape == (10, 3) and poses.dtype == np.float64
    assert not poses.flags.writeable
    with pytest.raises(ValueError):
        poses[0, 0] = 1.0
    assert world.commands.shape == (10, 2)
    before = poses.copy()
    world.step(5)
    assert world.tick == 5 and math.isclose(world.time_s, 5 * 0.032)
    # A live view onto the robots' poses (no copy): it shows the new state.
    assert not np.array_equal(poses, before)
    assert np.array_equal(poses, world.poses)
    assert np.shares_memory(poses, world.poses)
    light = world.sensors("light")
    assert light.shape == (10, 8)
    assert ((light >= 0) & (light <= 1)).all()
    assert world.sensors("light", raw=True).shape == (10, 8)
    assert world.sensors("proximity").shape == (10, 8)
    with pytest.raises(KeyError):
        world.sensors("sonar")
    assert len(world.states) == 10 and all(isinstance(s, str) for s in world.states)
    del world  # the view keeps the world alive
    assert poses.shape == (10, 3) and np.isfinite(poses).all()


def test_the_same_run_as_the_command(cli, tmp_path):
    path = config("mobbing", "world.json")
    trace, events = str(tmp_path / "trace.jsonl"), str(tmp_path / "events.jsonl")
    scenario = vehicles.load_scenario(path, duration_s=K * 0.032)
    assert scenario.steps == K
    cli("run", path, "--duration", repr(K * 0.032), "--trace", trace, "--trace-every", str(K),
        "--events", events)
    last = read_jsonl(trace)[-1]
    assert last["tick"] == K
    world = scenario.build()
    world.keep_events = True
    collected = []
    for _ in range(4):
        world.step(K // 4)
        collected += world.events()
    assert world.tick == K
    for i, robot in enumerate(last["robots"]):
        # bit for bit: the trace writes shortest round-trip doubles
        assert repr(world.poses[i, 0]) == repr(robot["x_m"])
        assert repr(world.poses[i, 1]) == repr(robot["y_m"])
        assert repr(world.poses[i, 2]) == repr(robot["yaw_rad"])
        assert tuple(world.commands[i]) == (robot["left"], robot["right"])
        assert world.states[i] == robot["state"]
        assert list(world.sensors("light")[i]) == robot["sensors"]["light"]["value"]
        assert world.robot(i)["x_m"] == robot["x_m"]
    assert collected == read_jsonl(events)
    assert world.events() == []
    # without keep_events: the last step's
    world.keep_events = False
    world.step(1)
    last_step = world.events()
    assert all(e["tick"] == K + 1 for e in last_step)
    assert world.events() == last_step


def test_keyboard_interrupt_stops_step_between_steps():
    import os
    import signal
    import threading
    world = vehicles.load_scenario(config("mobbing", "world.json")).build()
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        world.step(10**9)
    timer.join()
    assert 0 < world.tick < 10**9
    tick = world.tick
    world.step(1)
    assert world.tick == tick + 1


def test_golden_hash_from_python():
    """The C++ golden-hash check (tests/sim/test_kinematics.cpp) from Python: 10^4 steps of
    tests/sim/data/golden.json on 1 and 2 threads give the committed FNV-1a of the poses."""
    import struct

    for threads in (1, 2):
        scenario = vehicles.load_scenario(
            os.path.join(SOURCE, "tests", "sim", "data", "golden.json"))
        world = vehicles.World(scenario, threads=threads)
        world.step(10000)
        h = 0xcbf29ce484222325
        for byte in struct.pack("<%dd" % world.poses.size, *world.poses.ravel()):
            h = ((h ^ byte) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
        assert h == 0x945cbf426975e26e, (threads, hex(h))
