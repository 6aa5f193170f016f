#!/usr/bin/env python3
"""Plug-ins through the `vehicles` command: the test plug-in (probe_plugin.cpp) loaded with
--plugin and with a document's "plugins" list, its types in list, schema, validate, run and
sweep, its record in the manifest, and every refusal (each names the library, the reason and the
fix, and registers nothing).

  check_plugins.py --vehicles build/release/cli/vehicles --plugins build/release/tests/plugins \
      --source .
"""
import argparse
import csv
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile

FAILURES = []


def check(condition, what, detail=""):
    if not condition:
        FAILURES.append(what + (("\n    " + detail.strip().replace("\n", "\n    ")) if detail else ""))


def run(args, *, cwd=None):
    return subprocess.run([VEHICLES] + args, capture_output=True, text=True, cwd=cwd, timeout=120)


def read_json(path):
    with open(path) as f:
        return json.load(f)


def write_json(path, value):
    with open(path, "w") as f:
        json.dump(value, f)


def lib(name):
    return os.path.join(PLUGINS, "lib" + name + ".so")


def configs(name):
    return os.path.join(SOURCE, "tests", "plugins", "configs", name)


PROBE_TYPES = ["probe_spin", "probe_first", "probe_always", "probe_mark", "probe_constant",
               "probe_ticks"]


def check_types_everywhere():
    p = run(["--plugin", lib("probe"), "list"])
    check(p.returncode == 0, "list with the plug-in", p.stderr)
    for name in PROBE_TYPES:
        check(f"  {name}: " in p.stdout and "[plug-in probe 0.3.0]" in
              p.stdout.split(f"  {name}: ", 1)[-1].split("\n", 1)[0],
              f"list shows {name} as the plug-in's", p.stdout[-2000:])
    p = run(["list", "--json", "--plugin=" + lib("probe")])
    kinds = {e["type"]: e for e in json.loads(p.stdout)}
    for name in PROBE_TYPES:
        check(kinds.get(name, {}).get("plugin", {}).get("name") == "probe",
              f"list --json gives {name} its plug-in")
    check("plugin" not in kinds["fear"], "a built-in has no plug-in in list --json")
    # Without the plug-in, none of its types.
    p = run(["list"])
    check(all(name not in p.stdout for name in PROBE_TYPES), "list without the plug-in")

    p = run(["--plugin", lib("probe"), "schema"])
    schema = json.loads(p.stdout)
    text = json.dumps(schema)
    for name in PROBE_TYPES:
        check(f'"{name}"' in text, f"schema has {name}")
    check('"probe_spin"' not in run(["schema"]).stdout, "schema without the plug-in")
    try:
        import jsonschema
    except ImportError:
        jsonschema = None
    if jsonschema:
        # The committed schema's structure: one schema whose oneOf lists the document kinds.
        for name in ["probe_vehicle.json", "probe_world.json", "probe_robot.json"]:
            doc = read_json(configs(name))
            errors = list(jsonschema.Draft7Validator(schema).iter_errors(doc))
            check(not errors, f"the plug-in's schema accepts {name}",
                  "\n".join(e.message[:200] for e in errors[:3]))


def check_validate_run_sweep(tmp):
    names = ["probe_vehicle.json", "probe_world.json", "probe_robot.json",
             "probe_experiment.json"]
    p = run(["--plugin", lib("probe"), "validate"] + [configs(n) for n in names])
    check(p.returncode == 0 and p.stdout.count(": ok") == 4, "validate the plug-in's documents",
          p.stdout + p.stderr)
    p = run(["validate", configs("probe_vehicle.json")])
    check(p.returncode == 1 and 'the unknown type "probe_spin"' in p.stderr and
          "--plugin PATH" in p.stderr, "without the plug-in its type is unknown, with a hint",
          p.stderr)
    # A misspelt plug-in type gets the plug-in's name as a suggestion.
    bad = os.path.join(tmp, "misspelt.json")
    with open(bad, "w") as f:
        json.dump({"controller": {"behaviors": {"s": {"type": "probe_spn"}}, "arbiter": "s"}}, f)
    p = run(["--plugin", lib("probe"), "validate", bad])
    check(p.returncode == 1 and '(did you mean "probe_spin"?)' in p.stderr,
          "a misspelt plug-in type is suggested", p.stderr)

    # The world: the condition, action and sensor kind take both robots to "confirmed".
    p = run(["--plugin", lib("probe"), "run", configs("probe_world.json")])
    rows = [line.split() for line in p.stdout.splitlines() if line.strip()[:1].isdigit()]
    states = [r[4] for r in rows if len(r) > 5]
    check(p.returncode == 0 and states == ["confirmed", "confirmed"],
          "run: the plug-in's condition, action and sensor kind at work", p.stdout + p.stderr)

    # A sweep records the plug-in (name, version, path, hash) and measures with its metric.
    shutil.copy(lib("probe"), os.path.join(tmp, "libmine.so"))
    mine = os.path.join(tmp, "libmine.so")
    out = os.path.join(tmp, "sweep")
    p = run(["--plugin", mine, "sweep", configs("probe_experiment.json"), "--out", out])
    check(p.returncode == 0, "sweep with the plug-in", p.stderr)
    manifest = read_json(os.path.join(out, "manifest.json"))
    with open(mine, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()
    check(manifest.get("plugins") == [{"name": "probe", "version": "0.3.0",
                                       "path": os.path.realpath(mine), "sha256": digest}],
          "the manifest records the plug-in and its file's SHA-256", json.dumps(manifest)[:800])
    with open(os.path.join(out, "runs.csv")) as f:
        runs = list(csv.DictReader(f))
    check(len(runs) == 4 and all(r["probe_steps"] == r["steps"] for r in runs),
          "the plug-in's metric counts the steps", str(runs[:2]))

    # Resume: the same bytes resume; other bytes at the same path are refused.
    p = run(["--plugin", mine, "sweep", configs("probe_experiment.json"), "--out", out,
             "--resume"])
    check(p.returncode == 0, "resume with the same plug-in", p.stderr)
    shutil.copy(lib("probe_v2"), mine)
    p = run(["--plugin", mine, "sweep", configs("probe_experiment.json"), "--out", out,
             "--resume"])
    check(p.returncode == 1 and "written with other plug-ins" in p.stderr and
          "probe 0.3.0" in p.stderr and "probe 0.4.0" in p.stderr,
          "resume refused when the plug-in changed", p.stderr)

    # Merge: shards of one plug-in build, merged with another, are refused.
    shutil.copy(lib("probe"), mine)
    shards = []
    for i in range(2):
        shard = os.path.join(tmp, f"shard{i}")
        p = run(["--plugin", mine, "sweep", configs("probe_experiment.json"), "--out", shard,
                 "--shard", f"{i}/2"])
        check(p.returncode == 0, f"shard {i}", p.stderr)
        shards.append(shard)
    p = run(["--plugin", mine, "merge", configs("probe_experiment.json")] + shards +
            ["--out", os.path.join(tmp, "merged")])
    check(p.returncode == 0, "merge with the same plug-in", p.stderr)
    shutil.copy(lib("probe_v2"), mine)
    p = run(["--plugin", mine, "merge", configs("probe_experiment.json")] + shards +
            ["--out", os.path.join(tmp, "merged2")])
    check(p.returncode != 0 and "written with other plug-ins" in p.stderr,
          "merge refused when the plug-in changed", p.stderr)


def check_document_key(tmp):
    folder = os.path.join(tmp, "shared", "experiment")
    os.makedirs(folder)
    rel = os.path.relpath(lib("probe"), folder)
    vehicle = read_json(configs("probe_vehicle.json"))
    vehicle["plugins"] = [rel]
    doc = os.path.join(folder, "vehicle.json")
    write_json(doc, vehicle)
    # Relative to the document, from any working directory.
    p = run(["validate", doc], cwd="/")
    check(p.returncode == 0 and ": ok" in p.stdout, "a document's plugins list (relative path)",
          p.stdout + p.stderr)
    # Loaded both ways, it is the same library (loaded once).
    p = run(["--plugin", lib("probe"), "validate", doc])
    check(p.returncode == 0, "the same library by --plugin and by the document", p.stderr)

    # A sensor kind from a document's plug-in, after a robot model was read without it.
    robot = read_json(configs("probe_robot.json"))
    robot["base"] = os.path.join(SOURCE, "configs", "robots", "epuck.json")
    robot["plugins"] = [rel]
    robot_doc = os.path.join(folder, "robot.json")
    write_json(robot_doc, robot)
    p = run(["validate", robot["base"], robot_doc])
    check(p.returncode == 0 and p.stdout.count(": ok") == 2 and "probe[1]" in p.stdout,
          "a sensor kind loaded by a later document", p.stdout + p.stderr)

    # In an inline vehicle of a scenario: relative to the scenario's file.
    world = read_json(configs("probe_world.json"))
    world["vehicle"] = dict(vehicle)
    world["robot"] = os.path.join(SOURCE, "configs", "robots", "epuck.json")
    world["vehicle"]["controller"]["arbiter"]["transitions"][1]["when"] = {"flag": "probe:seen"}
    scenario = os.path.join(folder, "world.json")
    write_json(scenario, world)
    p = run(["validate", scenario], cwd="/")
    check(p.returncode == 0 and ": ok" in p.stdout, "an inline vehicle's plugins list",
          p.stdout + p.stderr)
    world["vehicle"]["plugins"] = ["libnone.so"]
    write_json(scenario, world)
    p = run(["validate", scenario])
    check(p.returncode == 1 and "at /vehicle/plugins/0:" in p.stderr and
          os.path.join(folder, "libnone.so") in p.stderr, "an inline vehicle's bad plugins",
          p.stderr)

    cases = [
        (["nowhere/libnone.so"], "/plugins/0", "does not exist"),
        ("libprobe.so", "/plugins", "an array of plug-in library paths"),
        ([""], "/plugins/0", "a plug-in library path"),
        ([os.path.relpath(lib("probe_abi99"), folder)], "/plugins/0", "ABI 99"),
    ]
    for plugins, pointer, text in cases:
        vehicle["plugins"] = plugins
        write_json(doc, vehicle)
        p = run(["validate", doc])
        check(p.returncode == 1 and f"at {pointer}:" in p.stderr and text in p.stderr,
              f"a document's bad plugins {plugins!r}", p.stderr)


def check_refusals(tmp):
    text_file = os.path.join(tmp, "notes.so")
    with open(text_file, "w") as f:
        f.write("not a library\n")
    cases = [
        (os.path.join(tmp, "missing.so"), "does not exist", "give the path of the plug-in's .so"),
        (tmp, "is not a regular file", "give the path"),
        (text_file, "is not a shared library", "give the plug-in's .so file"),
        (lib("probe_not_a_plugin"), "is not a vehicles plug-in", "define VEHICLES_PLUGIN(name"),
        (lib("probe_abi99"), "is built for plug-in ABI 99, and this vehicles has ABI 1",
         "rebuild it against this vehicles"),
        (lib("probe_other_build"), 'was built by another build ("vehicles 0.0.1, gcc 4.8"',
         "rebuild it with the same compiler"),
        (lib("probe_taken"), 'registers names already taken (by a built-in or an earlier '
         'plug-in): behaviour "fear"', "rename its types"),
        (lib("probe_throws"), "failed while registering its types: the probe refuses",
         "fix the plug-in's registration"),
        (lib("probe_empty"), "registers no type", "add its types"),
        (lib("probe_reserved"), 'failed while registering its types: type "probe_reserved" '
         'declares the reserved key "plugins"', "fix the plug-in's registration"),
    ]
    # (built in the plain build only: the sanitizer build loads sanitizer-built plug-ins)
    if os.path.exists(lib("probe_sanitized")):
        cases.append((lib("probe_sanitized"), "was built with sanitizers (it needs libasan",
                      "load it with the sanitizer build of vehicles"))
    for path, reason, fix in cases:
        p = run(["--plugin", path, "list"])
        check(p.returncode == 1 and f"error: plug-in {path}: {reason}" in p.stderr and
              f"fix: {fix}" in p.stderr and p.stdout == "",
              f"refused: {os.path.basename(path)}", p.stderr)
    # A second plug-in registering the first one's names.
    p = run(["--plugin", lib("probe"), "--plugin", lib("probe_v2"), "list"])
    check(p.returncode == 1 and 'arbiter "probe_first", behaviour "probe_spin", condition '
          '"probe_always", action "probe_mark", sensor "probe_constant", metric "probe_ticks"'
          in p.stderr, "a second plug-in with the same names", p.stderr)
    p = run(["list", "--plugin"])
    check(p.returncode == 1 and "--plugin needs a path" in p.stderr, "--plugin without a path",
          p.stderr)

    # Nothing half-registered: probe_taken registers the probe's types and "fear"; refused from a
    # document, the next document does not see its types.
    folder = os.path.join(tmp, "half")
    os.makedirs(folder)
    vehicle = read_json(configs("probe_vehicle.json"))
    first, second = os.path.join(folder, "a.json"), os.path.join(folder, "b.json")
    vehicle["plugins"] = [lib("probe_taken")]
    write_json(first, vehicle)
    del vehicle["plugins"]
    write_json(second, vehicle)
    p = run(["validate", first, second])
    check(p.returncode == 1 and 'behaviour "fear"' in p.stderr and
          'b.json: at /controller/behaviors/spin/type' in p.stderr and
          'the unknown type "probe_spin"' in p.stderr,
          "a refused plug-in registers none of its types", p.stderr)


def main():
    global VEHICLES, PLUGINS, SOURCE
    parser = argparse.ArgumentParser()
    parser.add_argument("--vehicles", required=True)
    parser.add_argument("--plugins", required=True, help="folder of the built test plug-ins")
    parser.add_argument("--source", required=True)
    a = parser.parse_args()
    VEHICLES, PLUGINS, SOURCE = (os.path.abspath(a.vehicles), os.path.abspath(a.plugins),
                                 os.path.abspath(a.source))
    with tempfile.TemporaryDirectory() as tmp:
        check_types_everywhere()
        check_validate_run_sweep(tmp)
        check_document_key(tmp)
        check_refusals(tmp)
    for f in FAILURES:
        print("FAIL:", f)
    print(f"{len(FAILURES)} failure(s)")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
