# A behaviour written in Python, registered under a type name and used from JSON in a world:
# a re-implementation of the built-in fear (behaviors/src/behaviors.cpp, Wiring with pose
# weights, linear transfer) gives the same poses bit for bit.
import json
import time

import pytest

import vehicles
from conftest import config


class PyFear(vehicles.Behavior):
    """vehicle 2a in Python: uncrossed excitatory, turns away from the stimulus"""

    def step(self, percept):
        g = percept["groups"][self.params["sensor"]]
        left = [1.0 if y > 0 else (0.0 if y < 0 else 0.5) for y in g["y_m"]]
        n_left = sum(left)
        n_right = sum(1.0 - s for s in left)
        drive = [0.0, 0.0]
        stimulus = 0.0
        for j, v in enumerate(g["values"]):
            s = min(max(v, 0.0), 1.0)
            stimulus = max(stimulus, s)
            drive[0] += (1.0 * left[j] / n_left if n_left > 0 else 0.0) * s
            drive[1] += (1.0 * (1.0 - left[j]) / n_right if n_right > 0 else 0.0) * s
        gain, bias = self.params["gain"], self.params["bias"]
        clamp = lambda x: min(max(x, -1.0), 1.0)  # noqa: E731
        activation = stimulus if stimulus > self.params["activation_threshold"] else 0.0
        return vehicles.Proposal(clamp(bias + gain * drive[0]), clamp(bias + gain * drive[1]),
                                 activation)


PARAMS = {
    "sensor": {"type": "string", "default": "light", "doc": "sensor group read"},
    "gain": {"default": 1.0, "min": -10.0, "max": 10.0, "doc": "scales the weighted drive"},
    "bias": {"default": 0.0, "min": -1.0, "max": 1.0, "doc": "drive with no stimulus"},
    "activation_threshold": {"default": 0.0, "min": 0.0, "max": 1.0, "doc": "active above"},
}


@pytest.fixture(scope="module")
def registered():
    if "py_fear" not in vehicles.registered_types():
        vehicles.register_behavior("py_fear", PyFear, params=PARAMS)
    return "py_fear"


def world_with(tmp_path, behavior_type, robots=1, name="world.json"):
    with open(config("examples", "braitenberg_2a.json")) as f:
        document = json.load(f)
    document.pop("$schema")
    document["robot"] = config("robots", "epuck.json")
    document["vehicle"] = {"controller": {
        "behaviors": {"fear": {"type": behavior_type, "sensor": "light", "gain": 3.0}},
        "arbiter": "fear"}}
    if robots > 1:
        document["generate"] = {"robots": robots - 1}
    path = str(tmp_path / name)
    with open(path, "w") as f:
        json.dump(document, f)
    return path


def test_registered_behaviour_is_checked_like_a_built_in(registered, tmp_path):
    assert registered in vehicles.registered_types()
    with pytest.raises(ValueError):
        vehicles.register_behavior("py_fear", PyFear, params=PARAMS)  # taken
    path = world_with(tmp_path, "py_fear")
    with open(path) as f:
        document = json.load(f)
    document["vehicle"]["controller"]["behaviors"]["fear"]["gain"] = 30
    with open(path, "w") as f:
        json.dump(document, f)
    with pytest.raises(vehicles.ConfigError) as caught:
        vehicles.load_scenario(path).build()
    assert caught.value.pointer.endswith("/gain")


def test_python_fear_equals_the_built_in(registered, tmp_path):
    steps = 300
    worlds = {}
    for kind in ("fear", registered):
        world = vehicles.load_scenario(world_with(tmp_path, kind, robots=5, name=kind + ".json"))
        worlds[kind] = world.build()
        worlds[kind].step(steps)
    a, b = worlds["fear"], worlds[registered]
    assert a.tick == b.tick == steps
    assert [repr(v) for v in a.poses.ravel()] == [repr(v) for v in b.poses.ravel()]
    assert a.winners == b.winners


def test_cost_per_call(registered, tmp_path, capsys):
    robots, steps = 20, 200
    seconds = {}
    for kind in ("fear", registered):
        world = vehicles.load_scenario(world_with(tmp_path, kind, robots=robots,
                                                  name=kind + "_cost.json")).build()
        start = time.perf_counter()
        world.step(steps)
        seconds[kind] = time.perf_counter() - start
    per_call = (seconds[registered] - seconds["fear"]) / (robots * steps)
    with capsys.disabled():
        print("\npython behaviour: %.1f us per call more than the C++ one (%d robots x %d steps: "
              "%.3f s vs %.3f s)" % (per_call * 1e6, robots, steps, seconds[registered],
                                     seconds["fear"]))
    assert per_call < 1e-3


def test_a_sweep_with_a_python_behaviour(registered, tmp_path):
    # the C++ fear and the Python one as a factor's levels: the same runs, on two jobs
    world = world_with(tmp_path, "fear", robots=3)
    path = str(tmp_path / "experiment.json")
    with open(path, "w") as f:
        json.dump({"scenario": world, "duration_s": 3.0, "worlds": {"count": 3, "seed": 1},
                   "factors": [{"name": "fear", "pointer": "/vehicle/controller/behaviors/fear/type",
                                "levels": ["fear", registered]}],
                   "metrics": [{"type": "motion"}]}, f)
    runs = vehicles.sweep(path, jobs=2, out=str(tmp_path / "out")).runs
    assert len(runs) == 6
    measures = [c for c in runs.columns if c not in ("run", "fear")]
    by_level = {level: frame[measures].reset_index(drop=True)
                for level, frame in runs.groupby("fear")}
    assert by_level["fear"].equals(by_level[registered])


def test_an_exception_in_a_python_behaviour_reaches_the_caller(tmp_path):
    class Boom(vehicles.Behavior):
        def step(self, percept):
            if percept["tick"] == 3:
                raise RuntimeError("boom at tick 3")
            return (0.1, 0.1, 1.0)

    if "py_boom" not in vehicles.registered_types():
        vehicles.register_behavior("py_boom", Boom, params={
            "sensor": {"type": "string", "default": "light"}, "gain": {"default": 1.0}})
    world = vehicles.load_scenario(world_with(tmp_path, "py_boom")).build()
    with pytest.raises(RuntimeError, match="boom at tick 3"):
        world.step(10)
    assert world.tick == 3
