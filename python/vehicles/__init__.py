"""The vehicles framework from Python (docs/python.md).

Documents and their errors (validate, load_scenario, ConfigError), worlds stepped at the C++
speed with their state as NumPy arrays (World), controllers on percept dicts (Controller),
behaviours written in Python (Behavior, register_behavior) and sweeps into pandas
(sweep, compare).
"""

import json as _json
import os as _os
from collections import namedtuple as _namedtuple

from ._vehicles import (  # noqa: F401
    ConfigError,
    Controller,
    PerceptError,
    Scenario,
    World,
    __version__,
    load_scenario,
    registered_types,
    schema,
    validate,
)
from . import _vehicles

__all__ = [
    "Behavior", "ConfigError", "Controller", "PerceptError", "Proposal", "Scenario", "SweepResult",
    "World", "behavior", "compare", "load_scenario", "register_behavior", "registered_types",
    "schema", "sweep", "validate",
]

# What a Python behaviour's step may return (a plain (left, right, activation) tuple does too).
Proposal = _namedtuple("Proposal", ["left", "right", "activation"])


class Behavior:
    """A behaviour written in Python: subclass it, define step(self, percept) returning
    (left, right, activation) or a Proposal, optionally reset(self), and register the class with
    register_behavior. The instance gets its parameters (declared and defaulted as for the
    built-ins) as the dict self.params, and its node name as self.node_name.

    percept: {"groups": {name: {"values", "raw", "x_m", "y_m", "yaw_rad"}}, "inbox": [...],
    "time_s", "tick", "robot_id", "seed"}. Called with the GIL held, once per tick it is asked
    for: the slow path (docs/python.md gives its cost per call).
    """

    def __init__(self, params):
        self.params = dict(params)

    def step(self, percept):
        raise NotImplementedError("a vehicles.Behavior defines step(self, percept)")

    def reset(self):
        pass

    def sensor_groups(self):
        """The sensor groups it reads (checked against the robot model when a world is built):
        by default the value of a "sensor" parameter."""
        sensor = self.params.get("sensor")
        return [sensor] if isinstance(sensor, str) else []


def data_dir():
    """The folder of the shipped data (its configs/, schema/ and examples/), as `vehicles
    --data-dir` prints it: PREFIX/share/vehicles for the module installed in
    PREFIX/lib/python3/dist-packages, else the source tree the module was built from."""
    installed = _os.path.normpath(_os.path.join(_os.path.dirname(_os.path.abspath(__file__)),
                                                "..", "..", "..", "..", "share", "vehicles"))
    for folder in (installed, _vehicles._source_dir):
        if _os.path.isfile(_os.path.join(folder, "configs", "robots", "epuck.json")):
            return folder
    raise FileNotFoundError("no shipped data in %s (the installed module's) or %s (the source "
                            "tree it was built from)" % (installed, _vehicles._source_dir))


def register_behavior(name, cls, params=None, doc=""):
    """Registers cls (a Behavior subclass, or any callable taking the params dict and returning
    an object with step) as the behaviour type `name`, usable from JSON next to the built-ins.

    params: {key: {"type": "number" | "integer" | "boolean" | "string" | "numbers",
    "default": ..., "min": ..., "max": ..., "doc": ...}}; "type" defaults to number, and a
    parameter without a default is required.
    """
    _vehicles._register_behavior(name, cls, dict(params or {}), doc or (cls.__doc__ or "").strip()
                                 .split("\n")[0])


def behavior(node):
    """A controller of one behaviour node ({"type": "fear", "gain": 3, ...}; a built-in or a
    type registered from Python), to call the behaviour alone on percepts: its step(percept)
    gives the behaviour's proposal as the decision (winner "b")."""
    return Controller.from_json({"behaviors": {"b": dict(node)}, "arbiter": "b"})


class SweepResult:
    """A finished (or sharded) sweep: its output folder read back.

    runs: runs.csv as a pandas DataFrame; summary: summary.json; analysis: analysis.json (None
    without ANOVAs); comparison: compare.json (None without a comparison); the texts the
    command prints (summary_text, compare_text, analysis_text) and the session's counts (ran,
    recorded, total, wall_s, jobs).
    """

    def __init__(self, outcome):
        self.__dict__.update(outcome)
        self._runs = None

    def _json(self, name):
        path = _os.path.join(self.out, name)
        if not _os.path.exists(path):
            return None
        with open(path, encoding="utf-8") as f:
            return _json.load(f)

    @property
    def runs(self):
        if self._runs is None:
            import pandas
            self._runs = pandas.read_csv(_os.path.join(self.out, "runs.csv"))
        return self._runs

    @property
    def summary(self):
        return self._json("summary.json")

    @property
    def analysis(self):
        return self._json("analysis.json")

    @property
    def comparison(self):
        return self._json("compare.json")

    @property
    def manifest(self):
        return self._json("manifest.json")

    def __repr__(self):
        return "SweepResult(%r, %d runs, ran %d in %.3f s)" % (self.out, self.total, self.ran,
                                                               self.wall_s)


def sweep(path, jobs=1, out=None, resume=False, progress=False):
    """`vehicles sweep PATH --jobs JOBS --out OUT [--resume]`, the GIL released while it runs;
    Ctrl-C (KeyboardInterrupt) stops it after the runs in flight, which are journaled
    (resume=True continues). out defaults to results/<experiment name>."""
    return SweepResult(_vehicles._sweep(str(path), int(jobs), str(out or ""), bool(resume), False,
                                        "", "", bool(progress)))


def compare(path, factor=None, baseline=None, jobs=1, out=None, resume=False, progress=False):
    """`vehicles compare PATH [--factor F] [--baseline B]`: a sweep with the experiment's
    comparison (its "compare" block, or the factor and baseline given); .comparison is
    compare.json."""
    return SweepResult(_vehicles._sweep(str(path), int(jobs), str(out or ""), bool(resume), True,
                                        factor or "", baseline or "", bool(progress)))
