# A tour of the Python module `vehicles` (docs/python.md), in cells (`# %%`) that an editor
# such as VS Code or Spyder runs one at a time, or run whole from the repository root:
#
#     PYTHONPATH=build/release/python /usr/bin/python3 examples/python/tour.py [--out DIR]
#
# It composes a vehicle in Python, puts it in a scenario, runs it and plots its trajectories,
# compares two arbiters for it, and runs the mobbing experiment into a pandas DataFrame.
# Everything it writes goes under --out (default results/python-tour); its documents go to a
# temporary folder that is removed at the end.

# %% Setup: the module, matplotlib without a display, the data folder
import argparse
import atexit
import json
import os
import shutil
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")  # no display needed: the figures are written as PNG files
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402
from matplotlib.transforms import Affine2D  # noqa: E402

import vehicles  # noqa: E402

parser = argparse.ArgumentParser(description="A tour of the Python module vehicles.")
parser.add_argument("--out", default=os.path.join("results", "python-tour"),
                    help="folder for the figures and the sweeps' outputs")
parser.add_argument("--jobs", type=int, default=2,
                    help="parallel runs in the sweeps (0: all cores)")
parser.add_argument("--data", default=None,
                    help="the folder holding configs/ (default: this repository, else the "
                         "installed share/vehicles)")
# (in a notebook, sys.argv holds the kernel's arguments: parse none of them)
args = parser.parse_args(None if __name__ == "__main__" and "ipykernel" not in sys.modules else [])


def data_dir():
    """The folder with configs/robots/epuck.json: --data, this repository, or the installed
    data beside the module (PREFIX/share/vehicles for PREFIX/lib/python3/dist-packages)."""
    here = os.path.dirname(os.path.abspath(globals().get("__file__", "examples/python/tour.py")))
    module = os.path.dirname(os.path.abspath(vehicles.__file__))
    candidates = [args.data, os.path.join(here, "..", ".."), os.getcwd(),
                  os.path.join(module, "..", "..", "..", "..", "share", "vehicles"),
                  "/usr/local/share/vehicles", "/usr/share/vehicles"]
    for candidate in candidates:
        if candidate and os.path.isfile(os.path.join(candidate, "configs", "robots", "epuck.json")):
            return os.path.realpath(candidate)
    sys.exit("no data folder with configs/robots/epuck.json: give it with --data")


DATA = data_dir()
OUT = os.path.abspath(args.out)
os.makedirs(OUT, exist_ok=True)
WORK = tempfile.mkdtemp(prefix="vehicles-tour-")  # the documents this tour writes
atexit.register(shutil.rmtree, WORK, ignore_errors=True)
started = time.perf_counter()
print("vehicles %s, data from %s, output to %s" % (vehicles.__version__, DATA, OUT))


def write_json(name, document):
    path = os.path.join(WORK, name)
    with open(path, "w", encoding="utf-8") as f:
        json.dump(document, f, indent=1)
    return path


# %% Compose a vehicle: fear of light over obstacle avoidance over cruising, under subsumption
vehicle = {
    "name": "shy explorer",
    "description": "composed in examples/python/tour.py",
    "controller": {
        "behaviors": {
            "fear": {"type": "fear", "sensor": "light", "gain": 3.0, "activation_threshold": 0.05},
            "avoid": {"type": "avoid_obstacles", "sensor": "proximity", "gain": 3.0,
                      "slowdown": 15.0, "activation_threshold": 0.01, "speed": 0.5},
            "cruise": {"type": "cruise", "speed": 0.5, "activation": 0.1},
        },
        # the first layer that is active wins
        "arbiter": {"type": "subsumption", "layers": ["fear", "avoid", "cruise"]},
    },
}
vehicle_path = write_json("vehicle.json", vehicle)
print(vehicles.validate(vehicle_path, robot=os.path.join(DATA, "configs", "robots", "epuck.json")))

# Its controller alone, on a percept built by hand: a light seen on the left (sensors 5 and 6
# of the e-puck's ring) makes fear win and turn the robot away, to the right (left > right).
controller = vehicles.Controller.from_json(vehicle["controller"])
ring = [-0.2967, -0.8727, -1.5708, -2.618, 2.618, 1.5708, 0.8727, 0.2967]
decision = controller.step({"groups": {
    "light": {"yaw_rad": ring, "values": [0, 0, 0, 0, 0, 0.5, 0.3, 0]},
    "proximity": {"yaw_rad": ring, "values": [0] * 8}}})
print("light on the left: winner %s, wheels (%.2f, %.2f)"
      % (decision["winner"], decision["left"], decision["right"]))

# %% A scenario using it: a 1.5 m x 1.5 m arena, a light in the middle, boxes and robots placed
# by the seeded generator
scenario_document = {
    "description": "examples/python/tour.py: the shy explorer around a light",
    "arena": {"width_m": 1.5, "height_m": 1.5},
    "ambient_irradiance": 1.0,
    "dt_s": 0.032,
    "duration_s": 40,
    "seed": 3,
    "robot": os.path.join(DATA, "configs", "robots", "epuck.json"),
    "vehicle": vehicle_path,
    "lights": [{"x_m": 0.75, "y_m": 0.75, "z_m": 0.0, "intensity": 0.01,
                "attenuation": [0, 0, 1]}],
    "generate": {"robots": 3, "boxes": 6, "clearance_m": 0.08, "wall_clearance_m": 0.05,
                 "box": {"size_x_m": 0.12, "size_y_m": 0.06, "height_m": 0.1}},
}
scenario_path = write_json("scenario.json", scenario_document)
print(vehicles.validate(scenario_path))
scenario = vehicles.load_scenario(scenario_path)

# %% Run it, keeping every robot's trajectory (poses is a live view: copy it each step)
world = scenario.build()
trajectory = [world.poses.copy()]
t0 = time.perf_counter()
for _ in range(scenario.steps):
    world.step()
    trajectory.append(world.poses.copy())
print("%d robots, %d steps (%.0f s simulated) in %.2f s"
      % (world.robot_count, world.tick, world.time_s, time.perf_counter() - t0))
for i, (x, y, yaw) in enumerate(world.poses):
    print("  robot %d ends at (%.3f, %.3f) m, winner %s" % (i, x, y, world.winners[i]))

# %% Plot the trajectories in the arena
layout = scenario.to_json()  # every object explicit, the generated boxes included
width, height = scenario.arena
fig, ax = plt.subplots(figsize=(7, 5.6))
ax.add_patch(Rectangle((0, 0), width, height, fill=False, lw=2, color="black"))
for box in layout["boxes"]:
    w, h = box["size_x_m"], box["size_y_m"]
    patch = Rectangle((box["x_m"] - w / 2, box["y_m"] - h / 2), w, h, color="saddlebrown",
                      alpha=0.8)
    patch.set_transform(Affine2D().rotate_around(box["x_m"], box["y_m"], box["yaw_rad"])
                        + ax.transData)
    ax.add_patch(patch)
for light in layout["lights"]:
    ax.plot(light["x_m"], light["y_m"], marker="*", ms=18, color="gold", mec="darkorange",
            ls="none", label="light")
for i in range(world.robot_count):
    xs = [p[i][0] for p in trajectory]
    ys = [p[i][1] for p in trajectory]
    line, = ax.plot(xs, ys, lw=1.2, label="robot %d" % i)
    ax.plot(xs[0], ys[0], "o", color=line.get_color())   # start
    ax.plot(xs[-1], ys[-1], "s", color=line.get_color())  # end
ax.set_xlim(-0.05, width + 0.05)
ax.set_ylim(-0.05, height + 0.05)
ax.set_aspect("equal")
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
ax.set_title("%s: %d s (o start, \u25a0 end)" % (vehicle["name"], scenario.duration_s))
ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "trajectory.png"), dpi=100)
plt.close(fig)
print("wrote", os.path.join(OUT, "trajectory.png"))

# %% Compare two arbiters for the same behaviours: subsumption against weighted fusion, on the
# same 8 generated worlds (paired), 30 s each
behaviours = ["fear", "avoid", "cruise"]
experiment = {
    "description": "examples/python/tour.py: subsumption against weighted fusion",
    "scenario": scenario_path,
    "duration_s": 30,
    "worlds": {"count": 8, "seed": 11},
    "factors": [{"name": "arbiter", "pointer": "/vehicle/controller/arbiter", "levels": [
        {"label": "subsumption", "value": {"type": "subsumption", "layers": behaviours}},
        {"label": "weighted", "value": {"type": "weighted", "inputs": behaviours}}]}],
    "metrics": [{"type": "motion", "reach_m": 0.1}, {"type": "arbitration"}],
    "summary": {"categorical": [], "numeric": []},
    "compare": {"factor": "arbiter", "baseline": "subsumption",
                "measures": ["distance_m", "near_obstacle_s", "collisions", "min_light_distance_m",
                             "won_fear", "won_avoid", "switches_per_min"]},
}
compare_out = os.path.join(OUT, "compare")
shutil.rmtree(compare_out, ignore_errors=True)  # this tour's previous comparison, if any
comparison = vehicles.compare(write_json("arbiters.json", experiment), jobs=args.jobs,
                              out=compare_out)
print(comparison)
measures = experiment["compare"]["measures"]
print(comparison.runs.groupby("arbiter")[measures].mean().T.round(3).to_string())

# the paired differences from subsumption (the report's second table)
report = comparison.compare_text.splitlines()
print("\n".join(line for line in report if line.strip().startswith(tuple(measures))
                and "weighted" in line))

fig, axes = plt.subplots(1, 3, figsize=(9, 3.2))
for ax, measure, unit in zip(axes, ["distance_m", "near_obstacle_s", "min_light_distance_m"],
                             ["m", "s", "m"]):
    per_world = comparison.runs.pivot_table(index="world", columns="arbiter", values=measure)
    for _, row in per_world.iterrows():  # one line per world: the pairing
        ax.plot([0, 1], [row["subsumption"], row["weighted"]], color="grey", alpha=0.5)
    ax.plot([0, 1], per_world[["subsumption", "weighted"]].mean(), "o-", color="C3", lw=2)
    ax.set_xticks([0, 1], ["subsumption", "weighted"])
    ax.set_xlim(-0.3, 1.3)
    ax.set_title(measure.replace("_", " "), fontsize=10)
    ax.set_ylabel(unit)
fig.suptitle("per world (grey) and mean (red), 8 worlds of 30 s", fontsize=10)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "compare.png"), dpi=100)
plt.close(fig)
print("wrote", os.path.join(OUT, "compare.png"))

# %% The mobbing experiment (configs/mobbing/experiment.json): call range x group size in 10
# worlds, 60 runs of 60 s, into a DataFrame
mobbing_out = os.path.join(OUT, "mobbing")
shutil.rmtree(mobbing_out, ignore_errors=True)
mobbing = vehicles.sweep(os.path.join(DATA, "configs", "mobbing", "experiment.json"),
                         jobs=args.jobs, out=mobbing_out)
print(mobbing)
runs = mobbing.runs
print(runs[["world", "range", "group_size", "outcome", "participation", "first_call_s"]].head())
participation = (runs.groupby(["range", "group_size"])["participation"]
                 .agg(["mean", "std", "min", "max", "count"]).round(1))
print("\nparticipation (% of the group mobbing) by call range and group size:")
print(participation.to_string())
print("\noutcomes:")
print(runs.groupby(["range", "group_size"])["outcome"].value_counts().unstack(fill_value=0)
      .to_string())

fig, ax = plt.subplots(figsize=(6, 3.5))
table = runs.pivot_table(index="range", columns="group_size", values="participation")
table.plot.bar(ax=ax, rot=0)
ax.set_xlabel("call range (m)")
ax.set_ylabel("participation (%)")
ax.set_ylim(0, 105)
ax.legend(title="group size")
ax.set_title("mobbing: mean participation over 10 worlds", fontsize=10)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "mobbing.png"), dpi=100)
plt.close(fig)
print("wrote", os.path.join(OUT, "mobbing.png"))
print("tour done in %.1f s" % (time.perf_counter() - started))
