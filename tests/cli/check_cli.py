#!/usr/bin/env python3
"""End-to-end checks of the vehicles CLI and its JSON Schema. One check per invocation:

    check_cli.py --vehicles BIN --source DIR --malformed BIN CHECK

Exits 0 when the check passes, 1 with a reason otherwise.
"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile


def run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, **kw)


def fail(message):
    print("FAIL:", message)
    sys.exit(1)


def expect(condition, message):
    if not condition:
        fail(message)


def configs(source):
    files = sorted(glob.glob(os.path.join(source, "configs", "**", "*.json"), recursive=True))
    expect(files, "no configs found")
    return files


def vehicle_files(source):
    return sorted(glob.glob(os.path.join(source, "configs", "vehicles", "*.json")))


def schema_of(opts):
    r = run([opts.vehicles, "schema"])
    expect(r.returncode == 0, "vehicles schema failed: " + r.stderr)
    return json.loads(r.stdout)


def validator(opts):
    import jsonschema  # python3-jsonschema

    schema = schema_of(opts)
    jsonschema.Draft7Validator.check_schema(schema)
    return jsonschema.Draft7Validator(schema)


def check_validate_configs(opts):
    files = vehicle_files(opts.source)
    r = run([opts.vehicles, "validate", *files])
    expect(r.returncode == 0, "validate failed:\n" + r.stderr)
    for f in files:
        expect(f + ": ok" in r.stdout, "no ok line for " + f)
    # Every shipped config of any kind validates, with no warning.
    everything = configs(opts.source)
    r = run([opts.vehicles, "validate", *everything], timeout=600)
    expect(r.returncode == 0 and r.stderr == "", "shipped configs: " + r.stderr)


def check_warnings(opts):
    """Allowed but unusual values are warnings (exit 0) from validate and run, said where they
    are written: a parameter outside its typical range, and a scenario with no robots."""
    epuck = os.path.join(opts.source, "configs", "robots", "epuck.json")
    vehicle = {"controller": {"behaviors": {"w": {"type": "wander", "period_s": 1500}},
                              "arbiter": "w"}}
    warning = ('at /controller/behaviors/w/period_s: warning: "period_s" is 1500, outside its '
               'typical range 0.5 to 60 (time between turn targets, s); is it in milliseconds?')
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "wander.json")
        with open(path, "w") as f:
            json.dump(vehicle, f)
        r = run([opts.vehicles, "validate", path])
        expect(r.returncode == 0 and r.stderr.strip() == path + ": " + warning, r.stderr)
        scenario = os.path.join(d, "scenario.json")
        with open(scenario, "w") as f:
            json.dump({"arena": {"width_m": 1, "height_m": 1}, "robot": epuck,
                       "vehicle": "wander.json", "generate": {"robots": 2}}, f)
        for args in (["validate", scenario], ["run", scenario, "--duration", "0.1"]):
            r = run([opts.vehicles] + args)
            expect(r.returncode == 0 and r.stderr.strip() == path + ": " + warning,
                   "%s: %s" % (args[0], r.stderr))
        inline = os.path.join(d, "inline.json")
        with open(inline, "w") as f:
            json.dump({"arena": {"width_m": 1, "height_m": 1}, "robot": epuck,
                       "vehicle": vehicle, "generate": {"robots": 2}}, f)
        r = run([opts.vehicles, "validate", inline])
        expect(r.returncode == 0 and
               r.stderr.strip() == inline + ": " + warning.replace("at /", "at /vehicle/"),
               r.stderr)
        with open(scenario, "w") as f:
            json.dump({"arena": {"width_m": 1, "height_m": 1}, "robot": epuck,
                       "vehicle": "wander.json"}, f)
        r = run([opts.vehicles, "validate", scenario])
        expect(r.returncode == 0 and "warning: the scenario places no robots" in r.stderr,
               r.stderr)
        # A value inside the typical range says nothing.
        vehicle["controller"]["behaviors"]["w"]["period_s"] = 1.5
        with open(path, "w") as f:
            json.dump(vehicle, f)
        r = run([opts.vehicles, "validate", path])
        expect(r.returncode == 0 and r.stderr == "", r.stderr)
        # A document's own numbers too: a scenario's step in milliseconds, from validate, run
        # and an experiment on it.
        with open(scenario, "w") as f:
            json.dump({"arena": {"width_m": 1, "height_m": 1}, "robot": epuck,
                       "vehicle": "wander.json", "dt_s": 5, "generate": {"robots": 2}}, f)
        experiment = os.path.join(d, "experiment.json")
        with open(experiment, "w") as f:
            json.dump({"scenario": "scenario.json", "metrics": [{"type": "motion"}]}, f)
        step = scenario + ': at /dt_s: warning: "dt_s" is 5, outside its typical range'
        for args in (["validate", scenario], ["run", scenario, "--duration", "10"],
                     ["validate", experiment]):
            r = run([opts.vehicles] + args)
            expect(r.returncode == 0 and r.stderr.startswith(step) and
                   "is it in milliseconds?" in r.stderr, "%s: %s" % (args, r.stderr))


def check_validate_errors(opts):
    with tempfile.TemporaryDirectory() as d:
        typo = os.path.join(d, "typo.json")
        with open(typo, "w") as out:
            out.write('{"controller": {"behaviors": {"flee": {"type": "fear", "gian": 2}},'
                      ' "arbiter": "flee"}}')
        syntax = os.path.join(d, "syntax.json")
        with open(syntax, "w") as out:
            out.write('{\n  "behaviors": {},\n  "arbiter": "x",,\n}\n')
        good = vehicle_files(opts.source)[0]
        r = run([opts.vehicles, "validate", good, typo, syntax])
        expect(r.returncode == 1, "validate of bad files exited %d" % r.returncode)
        expect(good + ": ok" in r.stdout, "the good file was not reported ok")
        expect(typo not in r.stdout and syntax not in r.stdout,
               "a bad file is named on stdout:\n" + r.stdout)
        expect(typo + ": at /controller/behaviors/flee/gian: expected one of the keys" in r.stderr
               and 'did you mean "gain"' in r.stderr, "typo message:\n" + r.stderr)
        expect(syntax + ": at the document root: expected valid JSON, found a syntax error at "
               "line 3, column" in r.stderr, "syntax message:\n" + r.stderr)
        r = run([opts.vehicles, "validate", os.path.join(d, "missing.json")])
        expect(r.returncode != 0 and "missing.json" in r.stderr, "missing file accepted")


def check_list(opts):
    r = run([opts.vehicles, "list"])
    expect(r.returncode == 0, "list failed")
    types = ["wiring", "fear", "aggression", "love", "explorer", "avoid_obstacles", "cruise",
             "wander", "subsumption", "weighted", "winner_take_all", "voting", "state_machine",
             "mobbing", "motion", "arbitration", "proximity", "light", "ground",
             "received", "sent", "sensor", "in_state_for_s", "flag", "all", "any", "not",
             "send", "set", "clear"]
    for t in types:
        expect("\n  %s: " % t in r.stdout, "list lacks " + t)
    r = run([opts.vehicles, "list", "--json"])
    listed = {t["type"]: t for t in json.loads(r.stdout)}
    expect(sorted(listed) == sorted(types), "list --json types: %s" % sorted(listed))
    gain = [p for p in listed["fear"]["params"] if p["name"] == "gain"][0]
    expect(gain["default"] == 1.0 and gain["min"] == -10 and gain["max"] == 10, str(gain))
    expect(listed["state_machine"]["kind"] == "arbiter", "state_machine kind")
    expect(listed["mobbing"]["kind"] == "metric" and "participation" in listed["mobbing"]["measures"],
           "mobbing metric: %s" % listed["mobbing"])
    expect(listed["ground"]["kind"] == "sensor" and listed["proximity"]["kind"] == "sensor",
           "sensor kinds: %s" % listed["ground"])
    expect(listed["received"]["kind"] == "condition" and listed["send"]["kind"] == "action",
           "conditions and actions: %s %s" % (listed["received"], listed["send"]))
    channel = [p for p in listed["received"]["params"] if p["name"] == "channel"]
    expect(len(channel) == 1 and channel[0]["default"] == -1, "received: %s" % channel)
    elevation = [p for p in listed["proximity"]["params"] if p["name"] == "elevation_rad"]
    expect(len(elevation) == 1 and elevation[0]["default"] == 0.0, "proximity params: %s" % elevation)
    # One kind, with an example node that is valid as written (every behaviour's and arbiter's
    # whose parameters all have defaults).
    for name, entry in listed.items():
        r = run([opts.vehicles, "list", name])
        expect(r.returncode == 0 and ("\n  %s: " % name) in r.stdout and
               r.stdout.count("\n  ") == 1 + len(entry["params"]) + 1
               + (1 if entry["kind"] == "metric" else 0), "list %s: %s" % (name, r.stdout))
        example = json.loads(r.stdout.split("example: ")[1].splitlines()[0])
        if entry["kind"] == "behavior" and not any(p["required"] for p in entry["params"]):
            with tempfile.TemporaryDirectory() as d:
                path = os.path.join(d, "v.json")
                with open(path, "w") as f:
                    json.dump({"behaviors": {"x": example}, "arbiter": "x"}, f)
                v = run([opts.vehicles, "validate", path])
                expect(v.returncode == 0, "list %s: its example: %s" % (name, v.stderr))
    r = run([opts.vehicles, "list", "wander"])
    expect("(typically 0.5 to 60)" in r.stdout and '"type":"wander","speed":0.4' in r.stdout,
           r.stdout)
    r = run([opts.vehicles, "list", "recieved"])
    expect(r.returncode == 1 and 'there is no kind "recieved" (did you mean "received"?)'
           in r.stderr, r.stderr)


def check_decide(opts):
    vehicle = os.path.join(opts.source, "configs", "mobbing", "controller.json")
    script = os.path.join(opts.source, "configs", "percepts", "mobbing_demo.json")
    r = run([opts.vehicles, "decide", vehicle, "--percepts", script, "--json"])
    expect(r.returncode == 0, "decide failed: " + r.stderr)
    ticks = [json.loads(line) for line in r.stdout.splitlines()]
    expect(len(ticks) == 15, "expected 15 ticks, got %d" % len(ticks))
    states = [t["state"] for t in ticks]
    switch = states.index("mob")
    expect(all(s == "avoid" for s in states[:switch]) and all(s == "mob" for s in states[switch:]),
           "states: %s" % states)
    expect(ticks[switch]["transitions"] == [{"machine": "/controller/arbiter", "from": "avoid",
                                             "to": "mob"}], str(ticks[switch]))
    calls = [t["tick"] for t in ticks if {"channel": 1, "payload": "must mob"} in t["sent"]]
    expect(calls and max(calls) < switch, "calls %s before switch %d" % (calls, switch))
    oks = [t["tick"] for t in ticks if {"channel": 1, "payload": "ok"} in t["sent"]]
    expect(len(oks) == 1 and oks[0] > switch, "the late 'must mob' is answered once: %s" % oks)
    winners = [t["winner"] for t in ticks]
    expect(winners[0] == "cruise" and "avoid" in winners and "flee" in winners[:switch]
           and winners[switch] == "chase", "winners: %s" % winners)
    for t in ticks:
        active = sum(c["weight"] for c in t["contributions"])
        expect(abs(active - 1.0) < 1e-12, "shares sum to %r" % active)
        expect(-1 <= t["left"] <= 1 and -1 <= t["right"] <= 1, "command out of range")
    text = run([opts.vehicles, "decide", vehicle, "--percepts", script])
    expect(text.returncode == 0 and "avoid -> mob" in text.stdout
           and 'send "must mob"' in text.stdout, "text output:\n" + text.stdout)


def check_decide_errors(opts):
    vehicle = os.path.join(opts.source, "configs", "mobbing", "controller.json")
    with tempfile.TemporaryDirectory() as d:
        script = os.path.join(d, "script.json")
        with open(script, "w") as out:
            json.dump({"groups": {"light": {"yaw_rad": [0.3, -0.3], "y_m": [0.01, -0.01]}},
                       "ticks": [{"light": [0.1, 0.2]}]}, out)
        r = run([opts.vehicles, "decide", vehicle, "--percepts", script])
        expect(r.returncode == 1, "exit %d" % r.returncode)
        expect('the sensor group "proximity"' in r.stderr, r.stderr)
        r = run([opts.vehicles, "decide", vehicle])
        expect(r.returncode != 0 and "--percepts" in r.stderr + r.stdout, "no usage error")


def check_run_profile(opts):
    """run --profile prints each phase's time and what the phases did, after the summary; the
    robots' poses are those of a run without it."""
    scenario = os.path.join(opts.source, "configs", "mobbing", "world.json")
    plain = run([opts.vehicles, "run", scenario, "--duration", "2"], timeout=60)
    r = run([opts.vehicles, "run", scenario, "--duration", "2", "--profile"], timeout=60)
    expect(r.returncode == 0, "run --profile: " + r.stderr)
    expect(r.stdout.startswith(plain.stdout.split("steps ")[0]), "the summary changed")
    robots = [l for l in plain.stdout.splitlines() if l[:5].strip().isdigit()]
    expect(all(l in r.stdout for l in robots), "--profile changed the poses")
    profile = r.stdout[r.stdout.index("profile: "):]
    expect(profile.startswith("profile: 63 steps of 10 robots"), profile[:80])
    for phase in ("radio delivery", "sensing", "deciding", "kinematics", "collisions",
                  "observers", "step"):
        line = [l for l in profile.splitlines() if l.startswith(phase + " ")]
        expect(len(line) == 1 and line[0].split()[-1].isdigit(), "no row for " + phase)
    counts = re.search(r"per step: ([0-9.]+) proximity rays cast, ([0-9.]+) occluder tests, "
                       r"([0-9.]+) messages delivered, ([0-9.]+) collision passes", profile)
    expect(counts and 0 < float(counts.group(1)) <= 80 and float(counts.group(4)) >= 1,
           "counts: " + profile[-200:])


def check_run_options(opts):
    """Out-of-range or malformed numbers given to run and sweep are usage errors (exit 2) that
    name the option and what was given, and never start a run (a NaN or 1e300 s duration ran
    forever; --seed -1 wrapped around to 2^64 - 1; --shard 1/-1 read as shard 1 of 2^64 - 1)."""
    scenario = os.path.join(opts.source, "configs", "examples", "braitenberg_2b.json")
    experiment = os.path.join(opts.source, "configs", "mobbing", "experiment.json")
    bad_run = [("--duration", "nan"), ("--duration", "inf"), ("--duration", "1e300"),
               ("--duration", "-1"), ("--duration", "0x10"), ("--seed", "-1"),
               ("--seed", "99999999999999999999"), ("--seed", "9007199254740993"),
               ("--seed", "+3"), ("--seed", "1.5"), ("--threads", "0"), ("--threads", "257"),
               ("--trace-every", "0"), ("--trace-every", "99999999999999999999")]
    for option, value in bad_run:
        r = run([opts.vehicles, "run", scenario, option, value], timeout=60)
        expect(r.returncode == 2, "run %s %s: exit %d" % (option, value, r.returncode))
        expect(option in r.stderr and '"%s"' % value in r.stderr and "expected" in r.stderr,
               "run %s %s: %s" % (option, value, r.stderr))
        expect("steps" not in r.stdout, "run %s %s ran: %s" % (option, value, r.stdout))
    with tempfile.TemporaryDirectory() as d:
        for value in ["1/-1", "1/99999999999999999999", "-1/2", " 1/2", "1/2/3", "2/2"]:
            r = run([opts.vehicles, "sweep", experiment, "--out", os.path.join(d, "x"),
                     "--shard", value, "--quiet"], timeout=60)
            expect(r.returncode == 2 and '--shard expects i/n' in r.stderr
                   and '"%s"' % value in r.stderr, "--shard %r: %d %s" % (value, r.returncode,
                                                                        r.stderr))
        for value in ["-1", "4097", "1.5"]:
            r = run([opts.vehicles, "sweep", experiment, "--out", os.path.join(d, "x"),
                     "--jobs", value, "--quiet"], timeout=60)
            expect(r.returncode == 2 and "--jobs" in r.stderr, "--jobs %s: %s" % (value, r.stderr))
        expect(not os.path.exists(os.path.join(d, "x")), "a rejected sweep wrote its folder")
        # The largest seed a scenario file may hold is accepted, and the saved world loads back.
        saved = os.path.join(d, "world.json")
        r = run([opts.vehicles, "run", scenario, "--seed", "9007199254740992", "--duration",
                 "0.5", "--save-world", saved])
        expect(r.returncode == 0 and "(seed 9007199254740992)" in r.stdout, r.stdout + r.stderr)
        again = run([opts.vehicles, "run", saved, "--duration", "0.5"])
        expect(again.returncode == 0, "the saved world does not load: " + again.stderr)
        expect(again.stdout.splitlines()[2:] == r.stdout.splitlines()[2:],
               "the saved world ran differently:\n%s\n%s" % (r.stdout, again.stdout))


def check_validate_robot(opts):
    """A sensor group the vehicle reads and the robot model lacks is reported in the vehicle file,
    at the behaviour's "sensor" key, with the nearest group: by validate --robot, through the
    vehicle's own "robot", and from a scenario that uses the vehicle (naming the scenario)."""
    epuck = os.path.join(opts.source, "configs", "robots", "epuck.json")
    with open(os.path.join(opts.source, "configs", "vehicles", "fear_avoid.json")) as f:
        vehicle = json.load(f)
    vehicle["controller"]["behaviors"]["fear"]["sensor"] = "lights"
    where = "at /controller/behaviors/fear/sensor: expected a sensor group of robot model " \
            '"e-puck" (one of: light, proximity), found the group "lights" (did you mean ' \
            '"light"?), read by "fear"'
    with tempfile.TemporaryDirectory() as d:
        bad = os.path.join(d, "bad.json")
        with open(bad, "w") as f:
            json.dump(vehicle, f)
        r = run([opts.vehicles, "validate", bad])
        expect(r.returncode == 0, "without a model the vehicle is fine: " + r.stderr)
        r = run([opts.vehicles, "validate", bad, "--robot", epuck])
        expect(r.returncode == 1 and r.stderr.startswith(bad + ": " + where), r.stderr)
        good = os.path.join(opts.source, "configs", "vehicles", "fear_avoid.json")
        r = run([opts.vehicles, "validate", good, "--robot", epuck])
        expect(r.returncode == 0 and 'fits robot model "e-puck"' in r.stdout, r.stdout + r.stderr)
        # The vehicle's own robot model, named relative to it; a missing one at its key.
        with_robot = os.path.join(d, "with_robot.json")
        with open(with_robot, "w") as f:
            json.dump(dict(vehicle, robot=os.path.relpath(epuck, d)), f)
        r = run([opts.vehicles, "validate", with_robot])
        expect(r.returncode == 1 and where in r.stderr, r.stderr)
        with open(with_robot, "w") as f:
            json.dump(dict(vehicle, robot="no_such_model.json"), f)
        r = run([opts.vehicles, "validate", with_robot])
        expect(r.returncode == 1 and r.stderr.startswith(with_robot + ": at /robot: expected a "
                                                         "robot model file"), r.stderr)
        # From a scenario: the error is the vehicle's, and says who used it.
        scenario = os.path.join(d, "scenario.json")
        with open(scenario, "w") as f:
            json.dump({"arena": {"width_m": 1, "height_m": 1}, "robot": epuck,
                       "vehicle": "bad.json", "generate": {"robots": 3}}, f)
        r = run([opts.vehicles, "validate", scenario])
        expect(r.returncode == 1 and r.stderr.startswith(bad + ": " + where) and
               r.stderr.rstrip().endswith("\n  included from %s at /vehicle" % scenario), r.stderr)
        r = run([opts.vehicles, "validate", scenario, "--robot", epuck])
        expect(r.returncode == 1 and "a vehicle or controller (to check against --robot)"
               in r.stderr, r.stderr)


def check_level_errors(opts):
    """A mistake inside a factor level's value is reported in the experiment file, where the value
    is written (not in the scenario, where it is put); a misspelt --factor or --baseline of
    compare is the option's usage error, with the nearest name, and runs nothing."""
    with open(os.path.join(opts.source, "configs", "compare", "seeker_arbiters.json")) as f:
        doc = json.load(f)
    doc["scenario"] = os.path.join(opts.source, "configs", "compare", "cluttered.json")
    with tempfile.TemporaryDirectory() as d:
        good = os.path.join(d, "good.json")
        with open(good, "w") as f:
            json.dump(doc, f)
        doc["factors"][0]["levels"][1]["value"]["inputs"][1] = "lov"
        bad = os.path.join(d, "bad.json")
        with open(bad, "w") as f:
            json.dump(doc, f)
        r = run([opts.vehicles, "validate", bad])
        expect(r.returncode == 1 and r.stderr.startswith(
            bad + ': at /factors/0/levels/1/value/inputs/1: expected the name of a behaviour') and
            '(did you mean "love"?)' in r.stderr, r.stderr)
        out = os.path.join(d, "out")
        for option, value, expected in [
                ("--factor", "arbitr", 'vehicles compare: --factor: expected one of the factors: '
                                       'arbiter, found "arbitr" (did you mean "arbiter"?)'),
                ("--baseline", "wieghted", 'vehicles compare: --baseline: expected one of the '
                                           'levels of arbiter: subsumption, weighted, '
                                           'winner_take_all, voting, found "wieghted" (did you '
                                           'mean "weighted"?)')]:
            r = run([opts.vehicles, "compare", good, option, value, "--out", out])
            expect(r.returncode == 2 and r.stderr.strip() == expected, r.stderr)
            expect(not os.path.exists(out), "%s %s wrote its folder" % (option, value))


def check_integers(opts):
    """Every reader takes an integer as JSON Schema does: 3 and 3.0, not 3.5, so that the readers
    and the schema agree (the experiment reader took 3.0, the scenario reader refused it)."""
    v = validator(opts)
    epuck = os.path.join(opts.source, "configs", "robots", "epuck.json")
    vehicle = os.path.join(opts.source, "configs", "vehicles", "fear_avoid.json")
    scenario = {"arena": {"width_m": 1, "height_m": 1}, "robot": epuck, "vehicle": vehicle}
    wander = {"controller": {"behaviors": {"w": {"type": "wander"}}, "arbiter": "w"}}
    machine = {"controller": {"behaviors": {"w": {"type": "wander"}}, "arbiter": {
        "type": "state_machine", "initial": "a", "states": {"a": {"arbiter": "w"}},
        "transitions": [{"from": "a", "to": "a", "when": {"received": "x", "channel": 2}}]}}}
    with open(os.path.join(opts.source, "configs", "mobbing", "experiment.json")) as f:
        experiment = json.load(f)
    experiment["scenario"] = os.path.join(opts.source, "configs", "mobbing", "world.json")
    def at(doc, path, value):
        doc = json.loads(json.dumps(doc))
        target = doc
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
        return doc
    cases = [("scenario generate/robots", scenario, ["generate"], {"robots": 3}),
             ("scenario threads", scenario, ["threads"], 2),
             ("behaviour seed", wander, ["controller", "behaviors", "w", "seed"], 3),
             ("condition channel", machine, ["controller", "arbiter", "transitions", 0, "when",
                                             "channel"], 2),
             ("experiment worlds", experiment, ["worlds", "count"], 2)]
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "doc.json")
        for name, doc, key, value in cases:
            for given, ok in ((value, True), (json.loads(json.dumps(value).replace("3", "3.0")
                                                         .replace("2", "2.0")), True),
                              (json.loads(json.dumps(value).replace("3", "3.5")
                                          .replace("2", "2.5")), False)):
                written = at(doc, key, given)
                with open(path, "w") as f:
                    json.dump(written, f)
                r = run([opts.vehicles, "validate", path], timeout=300)
                expect((r.returncode == 0) == ok, "%s = %s: reader %s: %s" % (
                    name, json.dumps(given), "refuses" if r.returncode else "accepts", r.stderr))
                if not ok:
                    expect("an integer" in r.stderr or "a channel number" in r.stderr, r.stderr)
                expect(v.is_valid(written) == ok, "%s = %s: the schema %s it" % (
                    name, json.dumps(given), "accepts" if ok else "refuses"))


def check_help_examples(opts):
    """Every command's --help ends with examples; the files they name exist, and the quick ones
    that write nothing run as shown, from the repository's root."""
    r = run([opts.vehicles, "--help"])
    commands = [line.split()[0] for line in r.stdout.split("Subcommands:")[1].splitlines()
                if line.startswith("  ") and line.split()]
    expect(len(commands) >= 12, "commands: %s" % commands)
    quick = {"validate", "list", "decide"}
    for command in commands:
        r = run([opts.vehicles, command, "--help"])
        expect(r.returncode == 0 and "\nExamples:\n" in r.stdout, command + " --help: no examples")
        examples = [line.strip() for line in r.stdout.split("\nExamples:\n")[1].splitlines()
                    if line.strip().startswith("vehicles ")]
        expect(examples, command + ": no example lines")
        for example in examples:
            words = example.split()
            expect(words[1] == command, "%s: an example of another command: %s" % (command,
                                                                                  example))
            for word in words:
                if word.startswith("configs/"):
                    expect(os.path.exists(os.path.join(opts.source, word)),
                           "%s: %s names a missing file" % (command, word))
            if command in quick or example.endswith("braitenberg_2b.json --duration 10"):
                done = run([opts.vehicles] + words[1:], cwd=opts.source, timeout=120)
                expect(done.returncode == 0, "%s failed: %s" % (example, done.stderr))


def check_misspelt(opts):
    """A misspelt command or option is a usage error (exit 2) with the nearest match, and never
    starts anything; a word near nothing gets the list of commands or the command's help."""
    scenario = os.path.join(opts.source, "configs", "examples", "braitenberg_2b.json")
    cases = [
        (["comapre", "x.json"], 'there is no command "comapre" (did you mean "compare"?)'),
        (["valdiate", scenario], 'did you mean "validate"?'),
        (["frobnicate"], 'there is no command "frobnicate"; the commands are validate, list'),
        (["run", scenario, "--duraton", "5"], "run has no option --duraton (did you mean "
                                             "--duration?)"),
        (["run", scenario, "--seed=3", "--thread=2"], "(did you mean --threads?)"),
        (["sweep", scenario, "--shards", "1/2"], "(did you mean --shard?)"),
        (["run", scenario, "--zzzzzz"], "run has no option --zzzzzz; see vehicles run --help"),
    ]
    for args, expected in cases:
        r = run([opts.vehicles] + args, timeout=60)
        expect(r.returncode == 2 and expected in r.stderr,
               "%s: exit %d, %r" % (" ".join(args), r.returncode, r.stderr))
        expect("steps" not in r.stdout, "%s ran: %s" % (" ".join(args), r.stdout))
    # A real option's own errors keep their message.
    r = run([opts.vehicles, "run", scenario, "--duration", "x"])
    expect(r.returncode == 2 and '--duration: expected a number' in r.stderr, r.stderr)


def check_outputs_distinct(opts):
    """An output that would replace an input (the scenario, its robot model or vehicle, the runs
    table) or another output is a usage error, and every file stays as it was (--trace on the
    scenario replaced it; --save-world on the robot model replaced that)."""
    with tempfile.TemporaryDirectory() as d:
        example = os.path.join(opts.source, "configs", "examples", "braitenberg_2b.json")
        model = os.path.join(d, "model.json")
        vehicle = os.path.join(d, "vehicle.json")
        shutil.copy(os.path.join(opts.source, "configs", "robots", "epuck.json"), model)
        shutil.copy(os.path.join(opts.source, "configs", "vehicles", "aggression_2b.json"), vehicle)
        with open(example) as f:
            doc = json.load(f)
        doc.pop("$schema", None)
        doc["robot"], doc["vehicle"] = "model.json", "vehicle.json"
        scenario = os.path.join(d, "scenario.json")
        with open(scenario, "w") as f:
            json.dump(doc, f)
        files = {p: open(p, "rb").read() for p in (scenario, model, vehicle)}
        other = os.path.join(d, "out.jsonl")
        cases = [(["--trace", scenario], "--trace %s is the SCENARIO file" % scenario),
                 (["--save-world", model], "is the robot model file"),
                 (["--events", os.path.join(d, ".", "vehicle.json")], "is the vehicle file"),
                 (["--trace", other, "--events", os.path.join(d, "sub", "..", "out.jsonl")],
                  "--trace and --events name one file")]
        os.mkdir(os.path.join(d, "sub"))
        for args, message in cases:
            r = run([opts.vehicles, "run", scenario, "--duration", "0.5", *args], timeout=60)
            expect(r.returncode == 2 and message in r.stderr,
                   "%s: exit %d, %s" % (args, r.returncode, r.stderr))
        for p, text in files.items():
            expect(open(p, "rb").read() == text, "%s was changed" % p)
        expect(not os.path.exists(other), "a refused run wrote %s" % other)
        r = run([opts.vehicles, "run", scenario, "--duration", "0.5", "--trace", other])
        expect(r.returncode == 0 and os.path.exists(other), "a distinct --trace: " + r.stderr)
        runs = os.path.join(d, "runs.csv")
        with open(runs, "w") as f:
            f.write("world,range,dv\n1,a,1\n1,b,2\n2,a,3\n2,b,5\n")
        before = open(runs, "rb").read()
        r = run([opts.vehicles, "analyze", runs, "--dv", "dv", "--within", "range", "--subject",
                 "world", "--json", runs])
        expect(r.returncode == 2 and "--json %s is the RUNS file" % runs in r.stderr, r.stderr)
        expect(open(runs, "rb").read() == before, "analyze replaced its runs table")


def check_outputs_special(opts):
    """Outputs go where their path leads: a device or FIFO is written as a stream (it stays what
    it was), a symbolic link's target is written (the link stays), "-" is standard output, and a
    write error, also one that shows only at close (/dev/full), fails the command with the path
    and the reason. (Before, /dev/null and /dev/full became regular files, /dev/full returned
    success, a FIFO became a file and a link was replaced by a file.)"""
    import stat
    import threading

    scenario = os.path.join(opts.source, "configs", "mobbing", "world.json")
    base = [opts.vehicles, "run", scenario, "--duration", "0.5"]
    for dev in ("/dev/null", "/dev/full"):
        expect(stat.S_ISCHR(os.stat(dev).st_mode), dev + " is not a device to begin with")
    r = run(base + ["--trace", "/dev/null", "--events", "/dev/null"], timeout=60)
    expect(r.returncode == 0, "--trace /dev/null --events /dev/null: " + r.stderr)
    r = run(base + ["--events", "/dev/full"], timeout=60)
    expect(r.returncode == 1 and "cannot write /dev/full: No space left on device" in r.stderr,
           "--events /dev/full: exit %d, %s" % (r.returncode, r.stderr))
    r = run([opts.vehicles, "view", scenario, "--duration", "0.5", "--out", "/dev/full"],
            timeout=60)
    expect(r.returncode == 1 and "No space left on device" in r.stderr, "view --out /dev/full")
    for dev in ("/dev/null", "/dev/full"):
        expect(stat.S_ISCHR(os.stat(dev).st_mode), dev + " is no longer a device")
    with tempfile.TemporaryDirectory() as d:
        fifo = os.path.join(d, "fifo")
        os.mkfifo(fifo)
        got = []
        reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()))
        reader.start()
        r = run(base + ["--trace", fifo], timeout=60)
        reader.join(60)
        expect(r.returncode == 0 and stat.S_ISFIFO(os.stat(fifo).st_mode), "--trace FIFO: " +
               r.stderr)
        expect(got and got[0].startswith(b'{"dt_s"') and got[0].count(b"\n") == 17,
               "the FIFO's reader got %r" % (got[0][:80] if got else None))
        target, link = os.path.join(d, "target.jsonl"), os.path.join(d, "link.jsonl")
        open(target, "w").close()
        os.symlink("target.jsonl", link)
        r = run(base + ["--trace", link], timeout=60)
        expect(r.returncode == 0 and os.path.islink(link), "--trace LINK: " + r.stderr)
        expect(os.path.getsize(target) > 1000 and not os.path.exists(target + ".tmp"),
               "the link's target was not written")
        r = run(base + ["--trace", "-"], timeout=60)
        expect(r.returncode == 0 and r.stdout.startswith('{"dt_s"') and
               "real-time factor" in r.stderr and "real-time factor" not in r.stdout,
               "--trace -: the trace on stdout, the summary on stderr")
        r = run(base + ["--trace", "-", "--events", "-"], timeout=60)
        expect(r.returncode == 2 and "name one file (-)" in r.stderr, "two outputs on stdout")
        r = run([opts.vehicles, "view", scenario, "--duration", "0.5", "--out", d], timeout=60)
        expect(r.returncode == 1 and "it is a folder" in r.stderr, "view --out FOLDER: " + r.stderr)


def check_inputs_special(opts):
    """Inputs that are not regular files, or are larger than the stated limit, are refused at
    once with what they are (validate /dev/zero never ended), and a file a document names is
    reported at the key that names it."""
    with tempfile.TemporaryDirectory() as d:
        fifo, big = os.path.join(d, "fifo.json"), os.path.join(d, "big.json")
        os.mkfifo(fifo)
        with open(big, "wb") as f:
            f.truncate(300 << 20)  # (sparse: takes no disk)
        cases = [("/dev/zero", "expected a JSON file (a regular file), found a character device"),
                 (fifo, "found a FIFO (named pipe)"),
                 (big, "expected a JSON file of at most 256 MiB, found a file of 300 MiB")]
        for path, message in cases:
            r = run([opts.vehicles, "validate", path], timeout=30)
            expect(r.returncode == 1 and message in r.stderr,
                   "validate %s: exit %d, %s" % (path, r.returncode, r.stderr))
        r = run([opts.vehicles, "analyze", "/dev/zero", "--dv", "x", "--within", "a", "--subject",
                 "s"], timeout=30)
        expect(r.returncode == 1 and "a CSV table (a regular file)" in r.stderr,
               "analyze /dev/zero: " + r.stderr)
        # A file that a document names but that cannot be read is that document's error, at the
        # key that names it (before, only the missing file was named).
        with open(os.path.join(opts.source, "configs", "mobbing", "world.json")) as f:
            base = json.load(f)
        base["robot"] = os.path.join(opts.source, "configs", "robots", "epuck.json")
        base["vehicle"] = os.path.join(opts.source, "configs", "mobbing", "controller.json")
        vehicle = os.path.join(d, "vehicle.json")
        with open(vehicle, "w") as f:
            json.dump({"robot": "no_model.json", "controller": {
                "behaviors": {"c": {"type": "cruise"}}, "arbiter": "c"}}, f)
        cases = [({"robot": "no_such_model.json"}, "scenario.json: at /robot: expected a robot "
                  "model file (%s), found no such file" % os.path.join(d, "no_such_model.json")),
                 ({"vehicle": "no_such_vehicle.json"}, "scenario.json: at /vehicle: expected a "
                  "vehicle file (%s), found no such file" % os.path.join(d, "no_such_vehicle.json")),
                 ({"robots": [{"x_m": 0.5, "y_m": 0.5, "vehicle": "gone.json"}],
                   "generate": {"robots": 0, "boxes": 0, "lights": 0}},
                  "at /robots/0/vehicle: expected a vehicle file"),
                 ({"robot": None, "vehicle": "vehicle.json"},
                  "vehicle.json: at /robot: expected a robot model file (%s)" %
                  os.path.join(d, "no_model.json"))]
        for change, message in cases:
            doc = dict(base, **change)
            doc = {k: v for k, v in doc.items() if v is not None}
            scenario = os.path.join(d, "scenario.json")
            with open(scenario, "w") as f:
                json.dump(doc, f)
            r = run([opts.vehicles, "validate", scenario], timeout=30)
            expect(r.returncode == 1 and message in r.stderr,
                   "%s: exit %d, %s" % (change, r.returncode, r.stderr))
        world = os.path.join(opts.source, "configs", "mobbing", "world.json")
        r = run([opts.vehicles, "view", "--trace", fifo, "--world", world], timeout=30)
        expect(r.returncode == 1 and "a trace file (JSON Lines) (a regular file)" in r.stderr,
               "view --trace FIFO: " + r.stderr)


def check_out_of_memory(opts):
    """An allocation failure ends in a clear error naming what to do, never an abort (validate
    of a large world died of an uncaught std::bad_alloc, status 134; run said only "error:
    std::bad_alloc"). The process is given less address space than the world needs. (Not run
    under the sanitizers, whose shadow memory needs more address space than any such limit.)"""
    import resource

    with open(os.path.join(opts.source, "configs", "mobbing", "world.json")) as f:
        doc = json.load(f)
    with open(os.path.join(opts.source, "configs", "robots", "epuck.json")) as f:
        model = json.load(f)
    model["radio"]["buffer_size"] = 16
    doc.update({"arena": {"width_m": 80, "height_m": 80}, "robot": "model.json",
                "vehicle": os.path.join(opts.source, "configs", "mobbing", "controller.json")})
    doc["generate"]["robots"] = 20000
    with tempfile.TemporaryDirectory() as d:
        scenario = os.path.join(d, "crowd.json")
        with open(scenario, "w") as f:
            json.dump(doc, f)
        with open(os.path.join(d, "model.json"), "w") as f:
            json.dump(model, f)

        # Where the first allocation fails depends on the machine's libraries (CI aborted at
        # 120 MB inside a JSON destructor while this machine did not), so several limits are
        # tried: each must end in success or in the clear error, and the lowest in the error.
        def limited(mb):
            return lambda: resource.setrlimit(resource.RLIMIT_AS, (mb << 20, mb << 20))

        for command, limits in (("validate", range(60, 260, 10)), ("run", range(60, 420, 30))):
            args = [command, scenario] + (["--duration", "0.1"] if command == "run" else [])
            for mb in limits:
                r = subprocess.run([opts.vehicles, *args], capture_output=True, text=True,
                                   preexec_fn=limited(mb), timeout=120)
                if r.returncode == 0 and mb != limits[0]:
                    break
                expect(r.returncode == 1 and "out of memory (std::bad_alloc)" in r.stderr and
                       "memory_budget_mb" in r.stderr,
                       "%s with %d MB: exit %d, %s" % (command, mb, r.returncode,
                                                       r.stderr[-400:]))
        r = run([opts.vehicles, "validate", scenario], timeout=120)
        expect(r.returncode == 0, "without the limit the world fits: " + r.stderr)


def check_schema_valid(opts):
    validator(opts)


def check_schema_accepts_configs(opts):
    v = validator(opts)
    for f in configs(opts.source):
        with open(f) as text:
            doc = json.load(text)
        errors = sorted(v.iter_errors(doc), key=lambda e: list(e.path))
        expect(not errors, "%s rejected: %s" % (f, "; ".join(e.message for e in errors[:3])))


def check_schema_rejects_malformed(opts):
    v = validator(opts)
    cases = json.loads(run([opts.malformed]).stdout)
    expect(len(cases) >= 25, "only %d malformed cases" % len(cases))
    for case in cases:
        doc = json.loads(case["text"])
        rejected = not v.is_valid(doc)
        # Cases the schema cannot judge (references, cycles, reachability) are marked so; a
        # mismatch either way means the mark or the schema is wrong.
        expect(rejected == case["schema_rejects"],
               "%s: schema %s it" % (case["name"], "rejects" if rejected else "accepts"))
    # Scenario mistakes the reader refuses must be refused by the schema too (it once took
    # robots[].world_seed, which the reader rejects).
    base = {"arena": {"width_m": 1, "height_m": 1}, "robot": "configs/robots/epuck.json",
            "vehicle": "configs/vehicles/fear_avoid.json"}
    bad = {"world_seed in a robot": {"robots": [{"x_m": 0.5, "y_m": 0.5, "world_seed": 3}]},
           "a robot without y_m": {"robots": [{"x_m": 0.5}]},
           "an unknown top-level key": {"robot_count": 3}}
    with tempfile.TemporaryDirectory() as d:
        for name, extra in bad.items():
            doc = dict(base, **extra)
            path = os.path.join(d, "scenario.json")
            with open(path, "w") as f:
                json.dump(dict(doc, robot=os.path.join(opts.source, doc["robot"]),
                               vehicle=os.path.join(opts.source, doc["vehicle"])), f)
            r = run([opts.vehicles, "validate", path])
            expect(r.returncode == 1, "%s: the reader accepts it: %s" % (name, r.stdout))
            expect(not v.is_valid(doc), "%s: the schema accepts it" % name)


# Reader and schema agree on every key: for each document kind, every property the schema lists
# (at the top level and one object down) is read by the reader (a wrong value there is refused
# at that key, not as an unknown key), and a key the schema does not list is refused as unknown.
SCHEMA_KEY_KINDS = [
    # (definition, a valid document, keys holding paths to make absolute)
    ("scenario", "configs/mobbing/world.json", ["robot", "vehicle"]),
    ("robot_model", "configs/robots/epuck.json", ["base"]),
    ("experiment", "configs/mobbing/experiment.json", ["scenario"]),
    ("vehicle", "configs/vehicles/fear_avoid.json", ["robot"]),
    ("controller", "configs/mobbing/controller.json#/controller", []),
    ("percept_script", "configs/percepts/mobbing_demo.json", []),
]


def check_schema_keys(opts):
    schema = schema_of(opts)
    wrong = {"zz_not_a_key": [1]}  # (a value no property's schema takes as it is)

    def properties(definition):
        d = schema["definitions"][definition]
        return d.get("properties", {})

    with tempfile.TemporaryDirectory() as tmp:
        def validate(doc, name):
            path = os.path.join(tmp, name + ".json")
            with open(path, "w") as f:
                json.dump(doc, f)
            return run([opts.vehicles, "validate", path], timeout=120)

        walked = 0
        for definition, source, path_keys in SCHEMA_KEY_KINDS:
            source, _, inner = source.partition("#/")
            with open(os.path.join(opts.source, source)) as f:
                base = json.load(f)
            if inner:
                base = base[inner]
            folder = os.path.dirname(os.path.join(opts.source, source))
            for key in path_keys:
                if isinstance(base.get(key), str):
                    base[key] = os.path.join(folder, base[key])
            r = validate(base, definition)
            expect(r.returncode == 0, "%s: the base document fails: %s" % (source, r.stderr))
            props = properties(definition)
            expect(props, "the schema's %s lists no properties" % definition)
            targets = [("/" + k, [k]) for k in props]
            for k, p in props.items():  # one object down
                for sub in p.get("properties", {}):
                    targets.append(("/%s/%s" % (k, sub), [k, sub]))
            for pointer, path in targets:
                doc = json.loads(json.dumps(base))
                at = doc
                for part in path[:-1]:
                    at = at.setdefault(part, {})
                    expect(isinstance(at, dict), "%s: %s is not an object" % (source, part))
                at[path[-1]] = wrong
                r = validate(doc, definition)
                walked += 1
                lines = r.stderr.splitlines()
                mine = [l for l in lines if (": at %s" % pointer) in l]
                expect(r.returncode == 1 and mine,
                       "%s: a wrong value at %s is not refused there (the reader does not "
                       "read what the schema lists?):\n%s" % (definition, pointer, r.stderr))
                expect(not any("the unknown key \"%s\"" % path[-1] in l for l in mine),
                       "%s: %s is in the schema but the reader calls it unknown:\n%s"
                       % (definition, pointer, r.stderr))
            doc = dict(base, zz_unlisted=1)
            r = validate(doc, definition)
            expect(r.returncode == 1 and "the unknown key \"zz_unlisted\"" in r.stderr,
                   "%s: a key the schema does not list is not refused: %s"
                   % (definition, r.stderr))
        expect(walked >= 60, "only %d keys walked" % walked)
        print("%d keys walked" % walked)


def check_schema_committed(opts):
    path = os.path.join(opts.source, "schema", "vehicles.schema.json")
    with open(path) as text:
        committed = json.load(text)
    expect(committed == schema_of(opts),
           "schema/vehicles.schema.json is stale: regenerate with `vehicles schema > %s`" % path)


def check_reference(opts):
    """docs/reference.md is what `vehicles list --reference` prints, byte for byte, and names
    every kind `vehicles list` lists."""
    r = run([opts.vehicles, "list", "--reference"])
    expect(r.returncode == 0, "list --reference failed: " + r.stderr)
    path = os.path.join(opts.source, "docs", "reference.md")
    with open(path, newline="") as text:
        committed = text.read()
    expect(committed == r.stdout, "docs/reference.md is stale: regenerate it with "
           "`vehicles list --reference > docs/reference.md`")
    listed = json.loads(run([opts.vehicles, "list", "--json"]).stdout)
    for kind in listed:
        expect("\n### `%s`\n" % kind["type"] in committed, "reference.md lacks " + kind["type"])


def markdown_files(source):
    return [os.path.join(source, "README.md")] + sorted(
        glob.glob(os.path.join(source, "docs", "*.md")))


def prose(text):
    """The text of a Markdown document without its fenced code blocks and inline code spans
    (where brackets and parentheses are not links)."""
    text = re.sub(r"^(```|~~~).*?^\1[^\n]*$", "", text, flags=re.S | re.M)
    return re.sub(r"`[^`\n]*`", "", text)


def heading_anchors(text):
    """The anchors GitHub gives a document's headings: lower case, punctuation dropped, spaces
    as hyphens, a repeated one numbered (-1, -2, ...)."""
    anchors, seen = set(), {}
    for line in re.sub(r"^(```|~~~).*?^\1[^\n]*$", "", text, flags=re.S | re.M).splitlines():
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        anchor = re.sub(r"[^\w\- ]", "", m.group(1).lower()).replace(" ", "-")
        n = seen.get(anchor, 0)
        seen[anchor] = n + 1
        anchors.add(anchor if n == 0 else "%s-%d" % (anchor, n))
    for m in re.finditer(r'<a\s+(?:name|id)="([^"]+)"', text):
        anchors.add(m.group(1))
    return anchors


def check_docs_links(opts):
    """Every relative link and image of README.md and docs/*.md names a file of the repository
    (and an anchor of it that exists); no document points outside the repository."""
    source = os.path.realpath(opts.source)
    problems = []
    for path in markdown_files(source):
        name = os.path.relpath(path, source)
        with open(path) as f:
            text = f.read()
        for m in re.finditer(r"(?<![\w/])(\.\./)*shared/|\bDESIGN\.md\b", text):
            problems.append("%s names %s, outside the repository" % (name, m.group(0)))
        body = prose(text)
        targets = re.findall(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)", body)
        targets += re.findall(r"^\s*\[[^\]]+\]:\s*(\S+)", body, flags=re.M)
        targets += re.findall(r'(?:src|href)="([^"]+)"', body)
        for target in targets:
            if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                continue
            file, _, anchor = target.partition("#")
            linked = os.path.realpath(os.path.join(os.path.dirname(path), file)) if file else path
            if not (linked == source or linked.startswith(source + os.sep)):
                problems.append("%s: %s is outside the repository" % (name, target))
            elif not os.path.exists(linked):
                problems.append("%s: %s does not exist" % (name, target))
            elif anchor and linked.endswith(".md"):
                with open(linked) as f:
                    if anchor not in heading_anchors(f.read()):
                        problems.append("%s: %s has no heading with the anchor #%s" %
                                        (name, os.path.relpath(linked, source), anchor))
    expect(not problems, "broken links:\n  " + "\n  ".join(problems))


README_MAX_LINES = 220  # the whole README


def check_readme_claims(opts):
    """What the README says is true: the two set-up commands near the top, its length, its
    excerpt of the main job's output (the start of the collapsed block in docs/experiments.md),
    the default of --out, and the options of every command it shows."""
    with open(os.path.join(opts.source, "README.md")) as f:
        readme = f.read()
    lines = readme.splitlines()
    top = "\n".join(lines[:40])
    for command in ("bash scripts/bootstrap run", "bash scripts/bootstrap test"):
        expect("```sh\n%s\n```" % command in top, "README: %s is not near the top" % command)
    expect(len(lines) <= README_MAX_LINES, "README: %d lines, more than %d: move the detail to "
           "docs/" % (len(lines), README_MAX_LINES))
    # The main job's output: whole in docs/experiments.md (scripts/update-readme-results
    # rewrites it there), its start in the README.
    expect("<!-- run:begin -->" not in readme,
           "README: the main job's whole output belongs in docs/experiments.md")
    with open(os.path.join(opts.source, "docs", "experiments.md")) as f:
        experiments = f.read()
    block = re.search(r"^<details>.*?<!-- run:begin -->\n```\n(.*?)^```\n<!-- run:end -->"
                      r".*?^</details>\n", experiments, flags=re.S | re.M)
    expect(block, "docs/experiments.md: no collapsed block with the run:begin / run:end markers")
    excerpt = re.search(r"^<!-- run-excerpt:begin -->\n```\n(.*?)^```\n<!-- run-excerpt:end -->",
                        readme, flags=re.S | re.M)
    expect(excerpt, "README: no excerpt of the main job's output (run-excerpt:begin / end)")
    shown = excerpt.group(1).splitlines()
    expect(shown and shown[-1] == "..." and len(shown) > 1,
           "README: the excerpt of the main job's output does not end in ...")
    expect(block.group(1).splitlines()[:len(shown) - 1] == shown[:-1],
           "README: the excerpt of the main job's output is not the start of the block in "
           "docs/experiments.md (run scripts/update-readme-results)")
    expect("(docs/experiments.md#the-main-jobs-output)" in readme,
           "README: no link to the main job's whole output in docs/experiments.md")
    # --out: the README's default is the one --help states and the one sweep uses.
    claim = re.search(r"Without `--out`, `vehicles sweep` and `vehicles compare` write to "
                      r"`results/NAME`, NAME the experiment file's name without `\.json`",
                      readme.replace("\n", " "))
    expect(claim, "README: the sentence stating --out's default is gone (update this check)")
    expect(re.search(r"`--out` defaults to `results/` and the experiment file's name without "
                     r"`\.json`", experiments.replace("\n", " ")),
           "docs/experiments.md: the sentence stating --out's default is gone (update this check)")
    for command in ("sweep", "compare"):
        helptext = run([opts.vehicles, command, "--help"]).stdout
        out = re.search(r"^\s*--out\b(.*?)(?=^\s*-|\Z)", helptext, flags=re.S | re.M)
        said = " ".join(out.group(1).split()) if out else ""
        expect("default results/NAME, NAME the experiment file's name without .json" in said,
               "%s --help: --out does not say the README's default: %s" % (command, said))
    helptext = run([opts.vehicles, "run", "--help"]).stdout
    expect("--out" not in helptext, "run --help has an --out: say its default in the README")
    with tempfile.TemporaryDirectory() as d:
        experiment = small_experiment(opts, d, worlds=1, duration=1)
        r = run([opts.vehicles, "sweep", experiment, "--quiet"], cwd=d)
        expect(r.returncode == 0, "sweep without --out: " + r.stderr)
        expect(os.path.exists(os.path.join(d, "results", "small", "runs.csv")),
               "sweep small.json without --out did not write results/small: %s" % os.listdir(d))
    # Every `vehicles SUB ... --option` in the README's code blocks: SUB exists, and --help
    # lists each option.
    top_help = run([opts.vehicles, "--help"]).stdout
    top = top_help.split("Subcommands:")[-1]
    subcommands = set(re.findall(r"^  (\w+)\s", top, flags=re.M))
    helps = {}
    blocks = re.findall(r"^```([a-z]*)\n(.*?)^```", readme, flags=re.S | re.M)
    for block in [body for language, body in blocks if language in ("", "sh", "console")]:
        for line in block.replace("\\\n", " ").splitlines():
            line = re.sub(r"^\$ ", "", line.strip()).split("#")[0]
            for command in line.split("&&"):
                words = command.split()
                if len(words) < 2 or words[0] != "vehicles":
                    continue
                # Options before the command (--plugin PATH) are the top level's.
                while len(words) > 1 and words[1].startswith("--"):
                    option = words[1].split("=")[0]
                    expect(option in top_help.split("Subcommands:")[0],
                           "README: vehicles has no option %s" % option)
                    del words[1:2 if "=" in words[1] or option != "--plugin" else 3]
                if len(words) < 2:
                    continue
                sub = words[1]
                expect(sub in subcommands, "README: vehicles %s: no such command" % sub)
                if sub not in helps:
                    r = run([opts.vehicles, sub, "--help"])
                    expect(r.returncode == 0, "README: vehicles %s: no such command" % sub)
                    helps[sub] = r.stdout
                for word in words[2:]:
                    option = word.strip("[]").split("=")[0]
                    if option.startswith("--"):
                        expect(option in helps[sub], "README: vehicles %s has no option %s" %
                               (sub, option))
    expect(helps, "README: no vehicles command in its code blocks")


def small_experiment(opts, directory, worlds=2, duration=10):
    path = os.path.join(directory, "small.json")
    with open(path, "w") as out:
        json.dump({"scenario": os.path.join(opts.source, "configs", "mobbing", "world.json"),
                   "duration_s": duration, "worlds": {"count": worlds, "seed": 3},
                   "factors": [{"name": "range", "pointer": "/robot/radio/range_m",
                                "levels": [{"label": "inf", "value": -1}, 0.1]},
                               {"name": "group_size", "pointer": "/generate/robots",
                                "levels": [10, 3]}],
                   "metrics": [{"type": "mobbing"}]}, out)
    return path


OUTPUTS = ["runs.csv", "runs.jsonl", "events.jsonl", "summary.txt", "summary.json"]


def same_outputs(a, b):
    for name in OUTPUTS:
        with open(os.path.join(a, name), "rb") as x, open(os.path.join(b, name), "rb") as y:
            expect(x.read() == y.read(), "%s differs between %s and %s" % (name, a, b))


def check_sweep(opts):
    with tempfile.TemporaryDirectory() as d:
        exp = small_experiment(opts, d)
        out = os.path.join(d, "out")
        r = run([opts.vehicles, "sweep", exp, "--out", out, "--jobs", "2"])
        expect(r.returncode == 0, "sweep failed: " + r.stderr)
        expect("outcome: percent of runs" in r.stdout and "participation: mean (SD, n)" in r.stdout,
               "no summary tables:\n" + r.stdout)
        expect("ran 8 of 8 runs" in r.stderr, "no timing line: " + r.stderr)
        expect("\r" not in r.stderr, "a progress line although stderr is not a terminal")
        for name in OUTPUTS + ["timing.csv", "manifest.json", "journal.jsonl"]:
            expect(os.path.exists(os.path.join(out, name)), "no " + name)
        manifest = json.load(open(os.path.join(out, "manifest.json")))
        expect(manifest["runs"] == 8 and manifest["jobs"] == 2 and "sweep" in manifest["command"],
               str(manifest))
        # Again without --resume: refused, exit 1, files untouched.
        r = run([opts.vehicles, "sweep", exp, "--out", out, "--quiet"])
        expect(r.returncode == 1 and "--resume" in r.stderr, "rerun: %d %s" % (r.returncode, r.stderr))
        r = run([opts.vehicles, "sweep", exp, "--out", out, "--resume", "--quiet"])
        expect(r.returncode == 0 and r.stderr == "", "resume of a finished sweep: " + r.stderr)
        # Shards and merge.
        for i in range(2):
            r = run([opts.vehicles, "sweep", exp, "--out", os.path.join(d, "s%d" % i),
                     "--shard", "%d/2" % i, "--quiet"])
            expect(r.returncode == 0 and "vehicles merge" in r.stdout, r.stdout + r.stderr)
        r = run([opts.vehicles, "merge", exp, "--out", os.path.join(d, "merged"),
                 os.path.join(d, "s0"), os.path.join(d, "s1")])
        expect(r.returncode == 0, "merge: " + r.stderr)
        same_outputs(out, os.path.join(d, "merged"))
        r = run([opts.vehicles, "sweep", exp, "--shard", "2/2"])
        expect(r.returncode == 2 and "--shard" in r.stderr, "bad shard: " + r.stderr)
        # A bad factor: exit 1 before any run, naming file and pointer.
        doc = json.load(open(exp))
        doc["factors"][1]["pointer"] = "/generate/robot"
        bad = os.path.join(d, "bad.json")
        json.dump(doc, open(bad, "w"))
        r = run([opts.vehicles, "sweep", bad, "--out", os.path.join(d, "bad")])
        expect(r.returncode == 1 and bad in r.stderr and "/factors/1/pointer" in r.stderr
               and 'did you mean "robots"' in r.stderr, "bad factor: " + r.stderr)
        expect(not os.path.exists(os.path.join(d, "bad")), "an output folder for a bad experiment")
        r = run([opts.vehicles, "validate", exp])
        expect(r.returncode == 0 and "experiment, 8 runs" in r.stdout, r.stdout + r.stderr)
        # On a terminal (script(1) gives it one) the progress line appears; --quiet silences it.
        if shutil.which("script"):
            for quiet, wanted in (("", True), (" --quiet", False)):
                out = os.path.join(d, "tty" + quiet.strip())
                cmd = "%s sweep %s --out %s --jobs 2%s >/dev/null" % (opts.vehicles, exp, out, quiet)
                # Bytes: text mode would turn the progress line's carriage returns into newlines.
                r = subprocess.run(["script", "-q", "-e", "-c", cmd, "/dev/null"],
                                   capture_output=True)
                expect(r.returncode == 0, "sweep under script: %r" % r.stdout)
                shown = b"\r" in r.stdout and b"/8 runs" in r.stdout and b"runs/s" in r.stdout \
                    and b"ETA" in r.stdout
                expect(shown == wanted, "progress line%s: %r" % (quiet, r.stdout))


def check_sweep_killed(opts):
    """A sweep killed with SIGKILL mid-way resumes to the same bytes as an uninterrupted one."""
    import signal
    import time
    with tempfile.TemporaryDirectory() as d:
        exp = small_experiment(opts, d, worlds=6, duration=30)
        whole = os.path.join(d, "whole")
        r = run([opts.vehicles, "sweep", exp, "--out", whole, "--jobs", "2", "--quiet"])
        expect(r.returncode == 0, "sweep failed: " + r.stderr)
        cut = os.path.join(d, "cut")
        journal = os.path.join(cut, "journal.jsonl")
        p = subprocess.Popen([opts.vehicles, "sweep", exp, "--out", cut, "--jobs", "2", "--quiet"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.time() + 120
        lines = 0
        while time.time() < deadline and p.poll() is None:
            if os.path.exists(journal):
                with open(journal, "rb") as j:
                    lines = j.read().count(b"\n")
                if lines >= 4:
                    break
            time.sleep(0.002)
        if p.poll() is None:
            p.send_signal(signal.SIGKILL)
        p.wait()
        expect(p.returncode == -signal.SIGKILL, "the sweep ended before it could be killed "
               "(%d journal lines); make the experiment longer" % lines)
        with open(journal, "rb") as j:
            recorded = j.read().count(b"\n") - 1
        expect(0 < recorded < 24, "%d runs recorded when killed" % recorded)
        expect(not os.path.exists(os.path.join(cut, "runs.csv")), "runs.csv of an unfinished sweep")
        r = run([opts.vehicles, "sweep", exp, "--out", cut, "--jobs", "1", "--resume"])
        expect(r.returncode == 0, "resume failed: " + r.stderr)
        expect("%d recorded before" % recorded in r.stderr, r.stderr)
        same_outputs(whole, cut)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--vehicles", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--malformed", required=True)
    parser.add_argument("check")
    opts = parser.parse_args()
    globals()["check_" + opts.check](opts)
    print("ok:", opts.check)


if __name__ == "__main__":
    main()
