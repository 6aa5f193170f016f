#!/usr/bin/python3
"""The outside example examples/plugin/ end to end, as a user of the installed package would use
it. Two stages, one per invocation:

    check_plugin_example.py build    --build DIR --source DIR --work DIR --cmake BIN --ctest BIN
                                     [--cxx COMPILER] [--generator NAME]
    check_plugin_example.py commands --build DIR --source DIR --work DIR

build: installs the project's build folder into WORK/prefix (cmake --install), configures and
builds examples/plugin against that prefix alone (-DCMAKE_PREFIX_PATH, find_package(vehicles)),
and runs its unit tests (ctest).

commands: with the INSTALLED command, WORK/prefix/bin/vehicles --plugin WORK/example/libcurious.so:
list and schema show the plug-in's behaviour, arbiter and metric; validate accepts the example's
configs (and, without the plug-in, refuses them) and suggests the right name for a misspelt one;
run runs the example's world; sweep runs a small experiment; compare compares the two arbiters
and writes its tables, with both arbiters' rows. A document's "plugins" list loads the plug-in
as --plugin does. The configs used are those installed with the package
(share/vehicles/examples/plugin/configs), whose robot model is the installed one. Runs are a few
simulated seconds each (about 30 s of simulated time in all).

Exits 0 when every check passes, 1 with the reason otherwise. Standard library only.
"""
import argparse
import csv
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys

TYPES = ("curious", "hysteresis", "light_visits")


def fail(message):
    print("FAIL:", message)
    sys.exit(1)


def expect(condition, message):
    if not condition:
        fail(message)


def run(args, timeout=600, **kw):
    print("$", " ".join(str(a) for a in args), flush=True)
    try:
        return subprocess.run([str(a) for a in args], capture_output=True, text=True,
                              timeout=timeout, **kw)
    except subprocess.TimeoutExpired:
        fail("timed out after %d s: %s" % (timeout, " ".join(str(a) for a in args)))


def ok(args, what, **kw):
    """Runs args and returns its result; fails with its output unless it exited 0."""
    r = run(args, **kw)
    expect(r.returncode == 0, "%s: exit %d\nstdout:\n%s\nstderr:\n%s"
           % (what, r.returncode, r.stdout[-4000:], r.stderr[-4000:]))
    return r


def paths(opts):
    work = os.path.abspath(opts.work)
    return {
        "prefix": os.path.join(work, "prefix"),
        "example": os.path.join(work, "example"),
        "out": os.path.join(work, "out"),
        "vehicles": os.path.join(work, "prefix", "bin", "vehicles"),
        "plugin": os.path.join(work, "example", "libcurious.so"),
    }


# --- build -----------------------------------------------------------------------------------

def stage_build(opts):
    p = paths(opts)
    for d in (p["prefix"], p["example"], p["out"]):
        shutil.rmtree(d, ignore_errors=True)
    ok([opts.cmake, "--install", opts.build, "--prefix", p["prefix"]], "cmake --install")
    expect(os.access(p["vehicles"], os.X_OK), "the install has no bin/vehicles")

    # Only the temporary prefix: no package registry, no system-wide vehicles.
    source = os.path.join(opts.source, "examples", "plugin")
    # The compiler of the build: the command refuses a plug-in built by another.
    configure = [opts.cmake, "-S", source, "-B", p["example"], "-DCMAKE_BUILD_TYPE=Release",
                 "-DCMAKE_PREFIX_PATH=" + p["prefix"], "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF",
                 "-DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF"]
    if opts.cxx:
        configure.append("-DCMAKE_CXX_COMPILER=" + opts.cxx)
    if opts.generator:
        configure += ["-G", opts.generator]
    ok(configure, "configuring examples/plugin")
    with open(os.path.join(p["example"], "CMakeCache.txt")) as f:
        cache = f.read()
    found = [line.split("=", 1)[1] for line in cache.splitlines()
             if line.startswith("vehicles_DIR:")]
    expect(found and os.path.realpath(found[0]).startswith(os.path.realpath(p["prefix"]) + os.sep),
           "find_package(vehicles) found %s, not the package in %s" % (found, p["prefix"]))
    ok([opts.cmake, "--build", p["example"], "-j2"], "building examples/plugin", timeout=1200)
    expect(os.path.isfile(p["plugin"]), "no libcurious.so in " + p["example"])

    # The plug-in links none of the framework's libraries: they come from the command.
    r = ok(["readelf", "-d", p["plugin"]], "readelf -d libcurious.so")
    needed = [line for line in r.stdout.splitlines() if "(NEEDED)" in line]
    expect(not [line for line in needed if "vehicles" in line],
           "libcurious.so needs a framework library:\n" + "\n".join(needed))

    r = ok([opts.ctest, "--test-dir", p["example"], "--output-on-failure"], "the example's ctest")
    print(r.stdout)
    expect("100% tests passed" in r.stdout, "the example's tests did not all pass:\n" + r.stdout)


# --- commands --------------------------------------------------------------------------------

def stage_commands(opts):
    p = paths(opts)
    expect(os.path.isfile(p["plugin"]), "no plug-in: run the build stage first")
    vehicles = [p["vehicles"], "--plugin", p["plugin"]]
    shutil.rmtree(p["out"], ignore_errors=True)

    # The example's configs as installed with the package (the same files as in the source tree).
    r = ok([p["vehicles"], "--data-dir"], "vehicles --data-dir")
    data = r.stdout.strip()
    expect(os.path.realpath(data).startswith(os.path.realpath(p["prefix"]) + os.sep),
           "--data-dir is %s, not in the prefix %s" % (data, p["prefix"]))
    configs = os.path.join(data, "examples", "plugin", "configs")
    names = ["curious.json", "curious_subsumption.json", "arena.json", "compare.json"]
    for name in names:
        installed = os.path.join(configs, name)
        expect(os.path.isfile(installed), "not installed: " + installed)
        with open(installed) as a, open(os.path.join(opts.source, "examples", "plugin",
                                                     "configs", name)) as b:
            expect(a.read() == b.read(), installed + " differs from the source tree's")
    files = [os.path.join(configs, n) for n in names]

    # list: the three kinds, each with its own kind and parameters.
    r = ok(vehicles + ["list", "--json"], "list --json")
    kinds = {t["type"]: t for t in json.loads(r.stdout)}
    for name, kind in zip(TYPES, ("behavior", "arbiter", "metric")):
        expect(name in kinds, "list --json has no " + name)
        expect(kinds[name]["kind"] == kind, "%s is listed as a %s" % (name, kinds[name]["kind"]))
    r = ok(vehicles + ["list"], "list")
    for name in TYPES:
        expect("\n  %s: " % name in r.stdout, "list does not show " + name)
    r = ok(vehicles + ["list", "curious"], "list curious")
    for param in ("interest_s", "recovery_s", "close_above", "example:"):
        expect(param in r.stdout, "list curious does not show " + param + ":\n" + r.stdout)
    r = ok([p["vehicles"], "list", "--json"], "list --json without the plug-in")
    expect(not set(TYPES) & {t["type"] for t in json.loads(r.stdout)},
           "the plug-in's types are listed without --plugin")

    # schema: the behaviour and arbiter as node types, the metric among the metrics.
    r = ok(vehicles + ["schema"], "schema")
    schema = json.loads(r.stdout)
    definitions = schema.get("definitions", {})
    for name in ("curious", "hysteresis"):
        expect("type_" + name in definitions, "the schema has no definition of " + name)
    expect("interest_s" in json.dumps(definitions["type_curious"]),
           "the schema's curious has no interest_s")
    expect('"light_visits"' in json.dumps(definitions.get("experiment", {})),
           "the schema's experiment does not know the metric light_visits")

    # validate: the example's configs with the plug-in; without it they are refused.
    r = ok(vehicles + ["validate"] + files, "validate the example's configs")
    for f in files:
        expect(f + ": ok" in r.stdout, "no ok line for " + f + ":\n" + r.stdout)
    expect(r.stderr == "", "validate warned:\n" + r.stderr)
    r = run([p["vehicles"], "validate", files[0]])
    expect(r.returncode == 1 and "curious" in r.stderr,
           "without the plug-in, curious.json is not refused:\n" + r.stdout + r.stderr)

    # A misspelt behaviour, arbiter and metric, each with the plug-in's name suggested.
    os.makedirs(p["out"], exist_ok=True)
    with open(files[0]) as f:
        vehicle = json.load(f)
    with open(files[3]) as f:
        experiment = json.load(f)
    misspelt = {
        "behaviour": (["controller", "behaviors", "curious", "type"], "curiuos", vehicle,
                      "curious"),
        "arbiter": (["controller", "arbiter", "type"], "hysterisis", vehicle, "hysteresis"),
        "metric": (["metrics", 0, "type"], "light_visit", experiment, "light_visits"),
    }
    for what, (path, wrong, document, right) in misspelt.items():
        doc = json.loads(json.dumps(document))
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = wrong
        if "scenario" in doc:
            doc["scenario"] = os.path.join(configs, doc["scenario"])
        bad = os.path.join(p["out"], "misspelt_%s.json" % what)
        with open(bad, "w") as f:
            json.dump(doc, f)
        r = run(vehicles + ["validate", bad])
        expect(r.returncode == 1, "a misspelt %s validates:\n%s" % (what, r.stdout))
        expect('(did you mean "%s"?)' % right in r.stderr,
               "a misspelt %s gets no suggestion of %s:\n%s" % (what, right, r.stderr))

    # run: the example's world, 5 s, with a trace naming the arbiter's winners.
    trace = os.path.join(p["out"], "trace.jsonl")
    r = ok(vehicles + ["run", files[2], "--duration", "5", "--trace", trace], "run arena.json")
    print(r.stdout)
    simulated = re.search(r"simulated ([0-9.]+) s", r.stdout)
    expect(simulated and abs(float(simulated.group(1)) - 5.0) <= 0.032,
           "run did not simulate 5 s (to a step of 0.032 s):\n" + r.stdout)
    rows = [line.split() for line in r.stdout.splitlines()]
    header = next((i for i, row in enumerate(rows) if row[:1] == ["robot"]), None)
    expect(header is not None, "run printed no robot table:\n" + r.stdout)
    winners = [row[rows[header].index("winner")] for row in rows[header + 1:] if row]
    expect(len(winners) == 4 and set(winners) <= {"avoid", "curious", "wander"},
           "run's winners are not the vehicle's behaviours: %s" % winners)
    with open(trace) as f:
        expect("curious" in f.read(), "the trace never names curious")

    # sweep: both arbiters on one world of 5 s.
    small = dict(experiment, duration_s=5, worlds={"count": 1, "seed": 11},
                 scenario=os.path.join(configs, experiment["scenario"]))
    small.pop("compare")
    sweep_file = os.path.join(p["out"], "sweep.json")
    with open(sweep_file, "w") as f:
        json.dump(small, f, indent=1)
    sweep_out = os.path.join(p["out"], "sweep")
    r = ok(vehicles + ["sweep", sweep_file, "--out", sweep_out, "--quiet"], "sweep")
    print(r.stdout)
    with open(os.path.join(sweep_out, "runs.csv")) as f:
        runs = list(csv.DictReader(f))
    expect([row["arbiter"] for row in runs] == ["subsumption", "hysteresis"],
           "runs.csv's arbiters: %s" % [row.get("arbiter") for row in runs])
    for measure in ("light_visits", "near_light_share", "first_visit_s", "switches_per_min"):
        expect(measure in runs[0], "runs.csv has no column " + measure)
    for row in runs:
        visits = float(row["light_visits"])
        share = float(row["near_light_share"])
        expect(visits >= 0 and 0 <= share <= 1, "implausible light_visits in %s" % row)
    expect("light_visits" in r.stdout, "the sweep's summary does not show light_visits")
    # The manifest says what produced the results: the plug-in's name, version, file and hash.
    with open(os.path.join(sweep_out, "manifest.json")) as f:
        manifest = json.load(f)
    with open(p["plugin"], "rb") as f:
        sha256 = hashlib.sha256(f.read()).hexdigest()
    records = manifest.get("plugins", [])
    expect([(r.get("name"), r.get("version"), r.get("sha256")) for r in records]
           == [("curious", "1.0.0", sha256)]
           and os.path.realpath(records[0].get("path", "")) == os.path.realpath(p["plugin"]),
           "the sweep's manifest does not record the plug-in: %s" % records)

    # compare: both arbiters on 2 worlds of 5 s; its tables and files, with both arbiters.
    short = dict(experiment, duration_s=5, worlds={"count": 2, "seed": 11},
                 scenario=os.path.join(configs, experiment["scenario"]))
    compare_file = os.path.join(p["out"], "compare.json")
    with open(compare_file, "w") as f:
        json.dump(short, f, indent=1)
    compare_out = os.path.join(p["out"], "compare")
    r = ok(vehicles + ["compare", compare_file, "--out", compare_out, "--quiet"], "compare")
    print(r.stdout)
    for name in ("compare.txt", "compare.json", "compare.svg", "runs.csv", "summary.txt"):
        expect(os.path.isfile(os.path.join(compare_out, name)), "compare wrote no " + name)
    with open(os.path.join(compare_out, "compare.txt")) as f:
        text = f.read()
    expect(text.strip() and text.strip() in r.stdout, "compare did not print compare.txt")
    lines = text.splitlines()
    head = next((line for line in lines if line.split()[:1] == ["measure"]), "")
    expect("subsumption (baseline)" in head and "hysteresis" in head,
           "compare.txt's columns are not both arbiters:\n" + text)
    for measure in experiment["compare"]["measures"]:
        expect(any(line.split()[:1] == [measure] for line in lines),
               "compare.txt has no row " + measure + ":\n" + text)
    expect(any(line.split()[:2] == ["light_visits", "hysteresis"] for line in lines),
           "compare.txt has no paired difference of light_visits for hysteresis:\n" + text)
    with open(os.path.join(compare_out, "compare.json")) as f:
        comparison = f.read()
    json.loads(comparison)
    for word in ("subsumption", "hysteresis", "light_visits", "near_light_share"):
        expect(word in comparison, "compare.json does not mention " + word)
    with open(os.path.join(compare_out, "compare.svg")) as f:
        svg = f.read()
    expect(svg.startswith("<svg") or "<svg" in svg[:200], "compare.svg is not an SVG")
    expect("light_visits" in svg and "hysteresis" in svg, "compare.svg lacks light_visits")

    # A document's "plugins" list (relative to the document) loads the plug-in as --plugin does.
    listed = dict(small, plugins=[os.path.relpath(p["plugin"], p["out"])])
    listed_file = os.path.join(p["out"], "with_plugins.json")
    with open(listed_file, "w") as f:
        json.dump(listed, f, indent=1)
    r = ok([p["vehicles"], "validate", listed_file], "validate a document with \"plugins\"")
    expect(listed_file + ": ok" in r.stdout, "no ok line for " + listed_file)
    print("ok: the example builds and tests against the installed package, and every "
          "subcommand uses its plug-in")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("stage", choices=["build", "commands"])
    parser.add_argument("--build", required=True, help="the project's build folder")
    parser.add_argument("--source", required=True, help="the project's source folder")
    parser.add_argument("--work", required=True, help="a folder for the prefix and outputs")
    parser.add_argument("--cmake", default="cmake")
    parser.add_argument("--ctest", default="ctest")
    parser.add_argument("--cxx", help="the C++ compiler of the build (default: CMake's choice)")
    parser.add_argument("--generator", help="the CMake generator of the build")
    opts = parser.parse_args()
    {"build": stage_build, "commands": stage_commands}[opts.stage](opts)


if __name__ == "__main__":
    main()
