#!/usr/bin/python3
"""Stepping from Python against stepping from C++, and a Python behaviour's cost per call.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_step.py [--repetitions 5]

(a) Python: `world.step(steps)` on a 1000-robot world (the mobbing world, configs/mobbing/
    world.json, with its generator asked for 1000 robots, 30 boxes and 10 lights on a 10 m x
    10 m arena), timed from after the world is built;
(b) C++: the same scenario file stepped by the `vehicles` command of the same build
    (`vehicles run SCENARIO`), whose summary line's wall time is the stepping loop alone (the
    clock starts after the world is built and stops before the summary is printed);
(c) a Python behaviour: a world of N e-pucks each running a Python re-implementation of the
    built-in `fear` (python/tests/test_behavior.py's), against the same world with the C++
    `fear`: per call = (t_python - t_cpp) / calls, the calls counted by the Python behaviour.

The two sides of each comparison run alternately in the same process, several repetitions
each (the machine's speed drifts); medians are reported, the ratio (a)/(b) as the median of the
per-pair ratios with their range. Prints a Markdown table.
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import vehicles

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)


def default_command():
    # the build the module comes from: BUILD/python/vehicles/__init__.py -> BUILD/cli/vehicles
    build = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(vehicles.__file__))))
    candidate = os.path.join(build, "cli", "vehicles")
    return candidate if os.access(candidate, os.X_OK) else (shutil.which("vehicles") or "vehicles")


parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--repetitions", type=int, default=5, help="of each side (default 5)")
parser.add_argument("--robots", type=int, default=1000, help="of the stepping world (1000)")
parser.add_argument("--steps", type=int, default=500, help="of the stepping world (500)")
parser.add_argument("--behaviour-robots", type=int, default=30, help="of the behaviour world (30)")
parser.add_argument("--behaviour-steps", type=int, default=600, help="of the behaviour world (600)")
parser.add_argument("--vehicles", default=None, help="the vehicles command (default: the "
                    "module's build's cli/vehicles, else the one on PATH)")
args = parser.parse_args()
command = args.vehicles or default_command()
work = tempfile.mkdtemp(prefix="vehicles-python-step-")


def write(name, document):
    path = os.path.join(work, name)
    with open(path, "w", encoding="utf-8") as f:
        json.dump(document, f, indent=1)
    return path


def config(*parts):
    return os.path.join(SOURCE, "configs", *parts)


# %% (a) and (b): the 1000-robot mobbing world
with open(config("mobbing", "world.json"), encoding="utf-8") as f:
    world_document = json.load(f)
world_document.pop("$schema", None)
side = 10.0 * max(1.0, (args.robots / 1000) ** 0.5)
world_document["arena"].update({"width_m": side, "height_m": side})
world_document["robot"] = config("robots", "epuck.json")
world_document["vehicle"] = config("mobbing", "controller.json")
world_document["duration_s"] = args.steps * world_document["dt_s"]
world_document["generate"].update({"robots": args.robots, "boxes": 30, "lights": 10})
big = write("mobbing_%d.json" % args.robots, world_document)
scenario = vehicles.load_scenario(big)
assert scenario.steps == args.steps, (scenario.steps, args.steps)


def python_stepping():
    world = vehicles.load_scenario(big).build()
    start = time.perf_counter()
    world.step(args.steps)
    return time.perf_counter() - start


WALL = re.compile(r"^steps (\d+)\s+simulated [\d.]+ s\s+wall ([\d.]+) s", re.M)


def cpp_stepping():
    done = subprocess.run([command, "run", big], capture_output=True, text=True, check=True)
    found = WALL.search(done.stdout)
    if not found or int(found.group(1)) != args.steps:
        sys.exit("unexpected summary from %s run: %s" % (command, done.stdout[:300]))
    return float(found.group(2))


python_s, cpp_s = [], []
for k in range(args.repetitions):
    # alternate which side goes first, so that neither always follows the other
    order = (python_stepping, cpp_stepping) if k % 2 == 0 else (cpp_stepping, python_stepping)
    for f in order:
        (python_s if f is python_stepping else cpp_s).append(f())
ratios = sorted(p / c for p, c in zip(python_s, cpp_s))


# %% (c): a Python behaviour against the C++ one
class PyFear(vehicles.Behavior):
    """vehicle 2a in Python (python/tests/test_behavior.py): turns away from the light"""
    calls = 0
    percept = None

    def step(self, percept):
        PyFear.calls += 1
        PyFear.percept = percept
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


vehicles.register_behavior("bench_py_fear", PyFear, params={
    "sensor": {"type": "string", "default": "light"},
    "gain": {"default": 1.0, "min": -10.0, "max": 10.0},
    "bias": {"default": 0.0, "min": -1.0, "max": 1.0},
    "activation_threshold": {"default": 0.0, "min": 0.0, "max": 1.0}})

with open(config("examples", "braitenberg_2a.json"), encoding="utf-8") as f:
    small_document = json.load(f)
small_document.pop("$schema", None)
small_document["robot"] = config("robots", "epuck.json")
small_document["duration_s"] = args.behaviour_steps * small_document["dt_s"]
small_document["generate"] = {"robots": args.behaviour_robots - 1}
paths = {}
for kind in ("fear", "bench_py_fear"):
    small_document["vehicle"] = {"controller": {
        "behaviors": {"fear": {"type": kind, "sensor": "light", "gain": 3.0}}, "arbiter": "fear"}}
    paths[kind] = write(kind + ".json", small_document)


def behaviour_stepping(kind):
    world = vehicles.load_scenario(paths[kind]).build()
    assert world.robot_count == args.behaviour_robots
    before = PyFear.calls
    start = time.perf_counter()
    world.step(args.behaviour_steps)
    return time.perf_counter() - start, PyFear.calls - before


behaviour_s = {"fear": [], "bench_py_fear": []}
calls = 0
for k in range(args.repetitions):
    for kind in (("fear", "bench_py_fear") if k % 2 == 0 else ("bench_py_fear", "fear")):
        seconds, n = behaviour_stepping(kind)
        behaviour_s[kind].append(seconds)
        calls = max(calls, n)
t_cpp = statistics.median(behaviour_s["fear"])
t_py = statistics.median(behaviour_s["bench_py_fear"])
per_call = (t_py - t_cpp) / calls
# the Python arithmetic alone: the same step on one percept the world built, called directly
instance = PyFear({"sensor": "light", "gain": 3.0, "bias": 0.0, "activation_threshold": 0.0})
percept = PyFear.percept
own = []
for _ in range(args.repetitions):
    start = time.perf_counter()
    for _ in range(20000):
        instance.step(percept)
    own.append((time.perf_counter() - start) / 20000)
own_per_call = statistics.median(own)
shutil.rmtree(work, ignore_errors=True)

# %% the table
robots = args.robots


def spread(values):
    return "%.3f-%.3f" % (min(values), max(values))


print("%d robots (the mobbing world on %.0f m x %.0f m, 30 boxes, 10 lights), %d steps; "
      "%d repetitions of each side, alternating; `%s`" % (robots, side, side, args.steps,
                                                          args.repetitions, command))
print()
print("| measurement | median | range |")
print("|---|---:|---:|")
print("| (a) Python `world.step(%d)`, s | %.3f | %s |" % (args.steps, statistics.median(python_s),
                                                        spread(python_s)))
print("| (b) C++ `vehicles run` stepping wall, s | %.3f | %s |" % (statistics.median(cpp_s),
                                                               spread(cpp_s)))
print("| (a) / (b), per pair | %.3f | %s |" % (statistics.median(ratios), spread(ratios)))
print("| (c) %d robots x %d steps, C++ `fear`, s | %.4f | %s |" % (
    args.behaviour_robots, args.behaviour_steps, t_cpp, "%.4f-%.4f" % (
        min(behaviour_s["fear"]), max(behaviour_s["fear"]))))
print("| (c) the same, Python `fear` (%d calls), s | %.4f | %s |" % (
    calls, t_py, "%.4f-%.4f" % (min(behaviour_s["bench_py_fear"]),
                                max(behaviour_s["bench_py_fear"]))))
print("| (c) Python behaviour, us per call more than C++ | %.2f | |" % (per_call * 1e6))
print("| (c) of which its own Python code (step on a ready percept), us | %.2f | %s |" % (
    own_per_call * 1e6, "%.2f-%.2f" % (min(own) * 1e6, max(own) * 1e6)))
