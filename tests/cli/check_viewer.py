#!/usr/bin/env python3
"""End-to-end checks of `vehicles view` and `vehicles snapshot` (standard library only). One check
per invocation:

    check_viewer.py --vehicles BIN --source DIR CHECK

The pages' drawing is checked in a real browser by tests/browser/; these check what the command
writes: the replay document inlined in the page against the trace of the same run, the record
of an experiment's run against the sweep's, the SVG against the trace, and the usage errors.
"""
import argparse
import base64
import json
import os
import pty
import struct
import subprocess
import tempfile
import xml.etree.ElementTree as ET

from check_cli import expect, run  # (the CLI checks' helpers, beside this file)


def ok(r, what):
    expect(r.returncode == 0, "%s failed (%d):\n%s%s" % (what, r.returncode, r.stdout, r.stderr))


def replay_document(path):
    """The JSON document inlined in a page written by `vehicles view`."""
    with open(path, encoding="utf-8") as f:
        page = f.read()
    start_tag = '<script type="application/json" id="vehicles-replay">'
    expect(page.count(start_tag) == 1, "the page has no single replay script")
    start = page.index(start_tag) + len(start_tag)
    end = page.index("</script>", start)
    return page, json.loads(page[start:end])


def column(panel_value, fmt):
    raw = base64.b64decode(panel_value)
    size = struct.calcsize("<" + fmt)
    return struct.unpack("<%d%s" % (len(raw) // size, fmt), raw)


def trace_lines(path):
    with open(path) as f:
        lines = [json.loads(line) for line in f]
    expect(lines and lines[0].get("format") == "vehicles-trace" and lines[0].get("version") == 2,
           "the trace's first line is not a format 2 header: %r" % (lines[:1],))
    return lines[0], lines[1:]


def mobbing(opts):
    return os.path.join(opts.source, "configs", "mobbing", "world.json")


def check_view_page(opts):
    """The page of a scenario's run is self-contained and holds the trace's poses, states,
    winners, readings and inboxes."""
    with tempfile.TemporaryDirectory() as d:
        page_path, trace = os.path.join(d, "m.html"), os.path.join(d, "t.jsonl")
        r = run([opts.vehicles, "view", mobbing(opts), "--duration", "3", "--out", page_path])
        ok(r, "view")
        expect("94 frames of 10 robots" in r.stdout, "view's report: " + r.stdout)
        ok(run([opts.vehicles, "run", mobbing(opts), "--duration", "3", "--trace", trace]), "run")
        page, doc = replay_document(page_path)
        for outside in ("http://", "https://", "<link", " src=", "@import", "@VEHICLES"):
            # (the SVG namespace is the one address a page may name without fetching it)
            text = page.replace("http://www.w3.org/2000/svg", "")
            expect(outside not in text, "the page refers outside itself: %r" % outside)
        expect(doc["format"] == "vehicles-replay" and doc["version"] == 1, str(doc.get("format")))
        (p,) = doc["panels"]
        header, ticks = trace_lines(trace)
        expect(header["robots"] == p["count"] == 10 and p["frames"] == len(ticks) == 94,
               "frames %r of %r robots" % (p["frames"], p["count"]))
        pose, state = column(p["pose"], "f"), column(p["state"], "H")
        winner, tick = column(p["winner"], "h"), column(p["tick"], "I")
        raw = {g["group"]: (g["size"], column(g["raw"], "f")) for g in p["readings"]}
        offset, sender = column(p["inbox"]["offset"], "I"), column(p["inbox"]["sender"], "i")
        n = p["count"]
        for f, t in enumerate(ticks):
            expect(tick[f] == t["tick"], "frame %d: tick %d, trace %d" % (f, tick[f], t["tick"]))
            for i, robot in enumerate(t["robots"]):
                k = f * n + i
                for j, key in enumerate(("x_m", "y_m", "yaw_rad")):
                    expect(abs(pose[3 * k + j] - robot[key]) < 1e-5,
                           "frame %d robot %d %s: %r, trace %r" % (f, i, key, pose[3 * k + j],
                                                                  robot[key]))
                expect(p["states"][state[k]] == robot["state"], "state at %d/%d" % (f, i))
                w = p["behaviors"][winner[k]] if winner[k] >= 0 else ""
                expect(w == robot["winner"], "winner at %d/%d: %r, %r" % (f, i, w, robot["winner"]))
                for group, values in robot["sensors"].items():
                    size, col = raw[group]
                    got = col[k * size:k * size + len(values["raw"])]
                    expect(all(abs(a - b) <= 1e-4 * max(1, abs(b))
                               for a, b in zip(got, values["raw"])), "%s raw at %d/%d" % (group, f, i))
                inbox = [m["sender"] for m in robot["inbox"]]
                expect(list(sender[offset[k]:offset[k + 1]]) == inbox, "inbox at %d/%d" % (f, i))
        # The whole 60 s run, traced every tick, stays a few MB.
        full = os.path.join(d, "full.html")
        ok(run([opts.vehicles, "view", mobbing(opts), "--out", full]), "view 60 s")
        size_mb = os.path.getsize(full) / 1e6
        print("mobbing world, 60 s, every tick: %.2f MB" % size_mb)
        expect(size_mb < 6, "the 60 s page is %.2f MB" % size_mb)


def check_view_trace(opts):
    """A trace with its world gives the page of the run itself."""
    with tempfile.TemporaryDirectory() as d:
        trace, world = os.path.join(d, "t.jsonl"), os.path.join(d, "w.json")
        a, b = os.path.join(d, "a.html"), os.path.join(d, "b.html")
        ok(run([opts.vehicles, "run", mobbing(opts), "--duration", "2", "--trace", trace,
                "--trace-every", "2", "--save-world", world]), "run")
        ok(run([opts.vehicles, "view", "--trace", trace, "--world", world, "--out", a]),
           "view --trace")
        ok(run([opts.vehicles, "view", mobbing(opts), "--duration", "2", "--every", "2",
                "--out", b]), "view")
        (pa,), (pb,) = replay_document(a)[1]["panels"], replay_document(b)[1]["panels"]
        pa.pop("source"), pb.pop("source")
        expect(pa == pb, "the pages differ in: %s" % [k for k in pa if pa[k] != pb.get(k)])
        # The default name is the trace's, here.
        r = run([opts.vehicles, "view", "--trace", trace, "--world", world], cwd=d)
        ok(r, "view --trace (default --out)")
        expect(os.path.exists(os.path.join(d, "t.html")), "no t.html: " + r.stdout)


def check_view_run(opts):
    """--run ID replays exactly that run of a sweep: its record is the sweep's, byte for byte."""
    experiment = os.path.join(opts.source, "configs", "mobbing", "experiment.json")
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "sweep")
        ok(run([opts.vehicles, "sweep", experiment, "--out", out, "--jobs", "2", "--quiet"]),
           "sweep")
        with open(os.path.join(out, "runs.jsonl")) as f:
            records = f.read().splitlines()
        for run_id in (0, 41):
            page = os.path.join(d, "run%d.html" % run_id)
            ok(run([opts.vehicles, "view", experiment, "--run", str(run_id), "--out", page]),
               "view --run")
            (p,) = replay_document(page)[1]["panels"]
            expect(p["record"] == records[run_id],
                   "run %d's record:\n%s\nthe sweep's:\n%s" % (run_id, p["record"], records[run_id]))
            rec = json.loads(records[run_id])
            expect(p["source"]["run"] == run_id and p["source"]["range"] == rec["range"],
                   "source %r" % p["source"])
            expect(p["frames"] == rec["steps"], "%d frames for %d steps" % (p["frames"], rec["steps"]))


def check_view_side_by_side(opts):
    """--world I of a comparison: one panel per compared level, the same world and seed."""
    experiment = os.path.join(opts.source, "configs", "compare", "mobbing_arbiters.json")
    with tempfile.TemporaryDirectory() as d:
        page = os.path.join(d, "side.html")
        r = run([opts.vehicles, "view", experiment, "--world", "2", "--out", page])
        ok(r, "view --world")
        panels = replay_document(page)[1]["panels"]
        with open(experiment) as f:
            spec = json.load(f)
        factor = next(x for x in spec["factors"] if x["name"] == spec["compare"]["factor"])
        labels = [lvl["label"] if isinstance(lvl, dict) else json.dumps(lvl)
                  for lvl in factor["levels"]]
        expect([p["label"] for p in panels] == labels, "labels %r" % [p["label"] for p in panels])
        expect(len({(p["source"]["world"], p["source"]["seed"], p["frames"]) for p in panels}) == 1,
               "panels of different worlds, seeds or lengths")
        expect(len({p["pose"] for p in panels}) == len(panels), "the arbiters moved alike")
        for p in panels:
            expect(json.loads(p["record"])["arbiter"] == p["label"], "record of " + p["label"])


def check_snapshot(opts):
    """The SVG parses; one robot element per robot, at the trace's positions at T."""
    with tempfile.TemporaryDirectory() as d:
        svg, trace = os.path.join(d, "s.svg"), os.path.join(d, "t.jsonl")
        r = run([opts.vehicles, "snapshot", mobbing(opts), "--at", "5", "--trail-from", "2",
                 "--out", svg, "--title", "mobbing <&> 5 s"])
        ok(r, "snapshot")
        ok(run([opts.vehicles, "run", mobbing(opts), "--duration", "5", "--trace", trace]), "run")
        header, ticks = trace_lines(trace)
        last = ticks[-1]
        root = ET.parse(svg).getroot()
        ns = "{http://www.w3.org/2000/svg}"
        robots = [c for c in root.iter(ns + "circle") if c.get("class") == "robot"]
        expect(len(robots) == header["robots"] == 10, "%d robot discs" % len(robots))
        for c in robots:
            t = last["robots"][int(c.get("data-id"))]
            expect(abs(float(c.get("cx")) - t["x_m"]) <= 1e-5 and
                   abs(float(c.get("cy")) - t["y_m"]) <= 1e-5,
                   "robot %s at (%s, %s), trace (%r, %r)" % (c.get("data-id"), c.get("cx"),
                                                            c.get("cy"), t["x_m"], t["y_m"]))
            expect(c.get("data-state") == t["state"], "state of robot " + c.get("data-id"))
        trails = [p for p in root.iter(ns + "polyline") if p.get("class") == "trail"]
        expect({p.get("data-id") for p in trails} == {str(i) for i in range(10)}, "trails")
        texts = "".join(t.text or "" for t in root.iter(ns + "text"))
        expect("mobbing <&> 5 s" in texts and "t = 4.99 s" in texts and " m" in texts,
               "title, time and scale bar: " + texts)
        # An experiment's run: the world of `view --run` at that time.
        experiment = os.path.join(opts.source, "configs", "mobbing", "experiment.json")
        page = os.path.join(d, "run4.html")
        ok(run([opts.vehicles, "snapshot", experiment, "--run", "4", "--at", "30", "--out", svg]),
           "snapshot --run")
        ok(run([opts.vehicles, "view", experiment, "--run", "4", "--out", page]), "view --run")
        (p,) = replay_document(page)[1]["panels"]
        frame = round(30 / 0.032) - 1
        pose, n = column(p["pose"], "f"), p["count"]
        robots = [c for c in ET.parse(svg).getroot().iter(ns + "circle")
                  if c.get("class") == "robot"]
        expect(len(robots) == n, "%d discs for %d robots" % (len(robots), n))
        for c in robots:
            k = frame * n + int(c.get("data-id"))
            expect(abs(float(c.get("cx")) - pose[3 * k]) <= 2e-5 and
                   abs(float(c.get("cy")) - pose[3 * k + 1]) <= 2e-5, "run 4's robot %s" % c.get("data-id"))


def check_view_errors(opts):
    """Usage errors exit 2 with a message naming the option; bad input exits 1."""
    experiment = os.path.join(opts.source, "configs", "mobbing", "experiment.json")
    with tempfile.TemporaryDirectory() as d:
        trace, world = os.path.join(d, "t.jsonl"), os.path.join(d, "w.json")
        ok(run([opts.vehicles, "run", mobbing(opts), "--duration", "0.5", "--trace", trace,
                "--save-world", world]), "run")
        other = os.path.join(d, "other.json")
        with open(world) as f:
            w = json.load(f)
        w["robots"] = w["robots"][:3]
        with open(other, "w") as f:
            json.dump(w, f)
        cases = [
            (["view", experiment], 2, "give --run ID"),
            (["view", experiment, "--run", "60"], 2, "--run: expected a run id in [0, 59]"),
            (["view", experiment, "--world", "0"], 2, 'no "compare" block'),
            (["view", experiment, "--world", "x"], 2, "--world: expected a world index"),
            (["view", experiment, "--run", "1", "--seed", "3"], 2, "--seed and --duration"),
            (["view", mobbing(opts), "--run", "1"], 2, "is not one"),
            (["view", "--trace", trace], 2, "--trace needs --world"),
            (["view", mobbing(opts), "--trace", trace, "--world", world], 2, "not both"),
            (["view", mobbing(opts), "--out", mobbing(opts)], 2, "SCENARIO file"),
            (["view", "--trace", trace, "--world", other], 1, "a trace of 3 robots"),
            (["view", "--trace", world, "--world", world], 1, "vehicles run --trace"),
            (["view", mobbing(opts), "--every", "0"], 2, "--every"),
            (["snapshot", mobbing(opts), "--at", "0"], 2, "--at: expected a time of at least"),
            (["snapshot", mobbing(opts), "--at", "1", "--trail-from", "2"], 2, "--trail-from"),
            (["snapshot", mobbing(opts)], 2, "--at"),
            (["snapshot", experiment, "--at", "3"], 2, "give --run ID"),
            (["snapshot", experiment, "--run", "0", "--at", "61"], 2, "at most the run's 60 s"),
            (["snapshot", mobbing(opts), "--run", "0", "--at", "1"], 2, "is not one"),
        ]
        for args, code, text in cases:
            r = run([opts.vehicles, *args, *(["--out", os.path.join(d, "x")] if "--out" not in args
                                              else [])], cwd=d)
            expect(r.returncode == code and text in r.stderr,
                   "%s: exit %d (expected %d), stderr:\n%s" % (" ".join(args), r.returncode, code,
                                                               r.stderr))
            expect(not os.path.exists(os.path.join(d, "x")), "%s wrote its output" % args)


def check_progress(opts):
    """run and view show a progress line with an ETA on a terminal when a run takes over a
    second, and none when it does not or when stderr is not a terminal."""
    scenario = os.path.join(opts.source, "configs", "examples", "avoidance_10.json")

    def stderr_on_terminal(args):
        master, slave = pty.openpty()
        p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=slave)
        os.close(slave)
        text = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            text += chunk
        p.wait()
        os.close(master)
        return p.returncode, text.decode()

    with tempfile.TemporaryDirectory() as d:
        code, text = stderr_on_terminal([opts.vehicles, "run", scenario, "--duration", "20000"])
        expect(code == 0 and "steps" in text and "ETA" in text, "run, long: %r" % text[-300:])
        code, text = stderr_on_terminal([opts.vehicles, "view", scenario, "--duration", "20000",
                                         "--every", "100", "--out", os.path.join(d, "v.html")])
        expect(code == 0 and "ETA" in text, "view, long: %r" % text[-300:])
        code, text = stderr_on_terminal([opts.vehicles, "run", scenario, "--duration", "1"])
        expect(code == 0 and "ETA" not in text, "run, short: %r" % text)
        r = run([opts.vehicles, "run", scenario, "--duration", "20000"])
        expect(r.returncode == 0 and "ETA" not in r.stderr, "not a terminal: %r" % r.stderr)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--vehicles", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("check")
    opts = parser.parse_args()
    globals()["check_" + opts.check](opts)
    print("ok:", opts.check)


if __name__ == "__main__":
    main()
