#!/usr/bin/env python3
"""End-to-end checks of `vehicles analyze` and `vehicles plot`. One check per invocation:

    check_stats.py --vehicles BIN --source DIR CHECK

Exits 0 when the check passes, 1 with a reason otherwise. Uses only the standard library.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

SVG = "{http://www.w3.org/2000/svg}"
# Same tolerance as the C++ reference tests.
RELATIVE = 1e-6


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_cli import expect, fail, run  # noqa: E402  (the shared helpers)


def data(opts, name):
    return os.path.join(opts.source, "tests", "experiment", "data", name)


def analyze_a(opts, *extra, dv="participation"):
    return [opts.vehicles, "analyze", data(opts, "dataset_a.csv"), "--dv", dv,
            "--within", "group_size,range", "--subject", "world",
            "--levels", "range=inf,0.5,0.1", *extra]


def check_analyze_json(opts):
    """--json writes the numbers of the R reference (dataset a, participation)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "anova.json")
        r = run(analyze_a(opts, "--contrast", "range:helmert@h", "--json", out))
        expect(r.returncode == 0, "analyze failed: " + r.stderr)
        expect("Tests of within-subjects effects" in r.stdout, "no ANOVA table:\n" + r.stdout)
        expect(sorted(os.listdir(tmp)) == ["anova.json"], "left files: %s" % os.listdir(tmp))
        with open(out) as f:
            result = json.load(f)
    with open(data(opts, "dataset_a.json")) as f:
        ref = json.load(f)["outcomes"]["participation"]
    effects = {e["effect"]: e for e in result["effects"]}
    for mine, theirs in [("group_size", "A"), ("range", "B"), ("group_size x range", "AxB")]:
        for key in ["F", "p", "GG_epsilon", "GG_p", "HF_epsilon_raw", "HF_p", "partial_eta_sq"]:
            a, b = effects[mine][key], ref["anova"][theirs][key]
            expect(math.isclose(a, b, rel_tol=RELATIVE), "%s %s: %r vs %r" % (mine, key, a, b))
        if theirs != "A":
            for key in ["W", "chisq", "p"]:
                a, b = effects[mine]["mauchly"][key], ref["mauchly"][theirs][key]
                expect(math.isclose(a, b, rel_tol=RELATIVE), "%s %s: %r vs %r" % (mine, key, a, b))
        else:
            expect(effects[mine]["mauchly"]["p"] is None, "1-df Mauchly p must be null")
    contrast = result["contrasts"][0]
    expect(math.isclose(contrast["F"], ref["contrasts"]["B_main"]["limited_vs_inf"]["F"],
                        rel_tol=RELATIVE), "contrast F")


def check_analyze_degenerate_json(opts):
    """Dataset d, unanimous: undefined F is null, infinite F the string "inf"."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "anova.json")
        r = run([opts.vehicles, "analyze", data(opts, "dataset_d_edge.csv"), "--dv", "unanimous",
                 "--within", "group_size,range", "--subject", "world", "--json", out])
        expect(r.returncode == 0, "analyze failed: " + r.stderr)
        with open(out) as f:
            effects = json.load(f)["effects"]
    expect(effects[0]["F"] is None and effects[1]["F"] == "inf" and effects[2]["F"] is None,
           "F values: %r" % [e["F"] for e in effects])
    expect("undefined" in r.stdout, "the text table must say undefined")


def check_analyze_errors(opts):
    """Bad input: exit 1 with file, line/subject and what was expected; usage errors exit 2."""
    with tempfile.TemporaryDirectory() as tmp:
        with open(data(opts, "dataset_a.csv")) as f:
            lines = f.read().splitlines()
        missing = os.path.join(tmp, "missing.csv")
        with open(missing, "w") as f:
            f.write("\n".join(l for l in lines if not l.startswith("3,10,0.1,")) + "\n")
        r = run([opts.vehicles, "analyze", missing, "--dv", "participation", "--within",
                 "range,group_size", "--subject", "world"])
        expect(r.returncode == 1, "missing cell: exit %d" % r.returncode)
        expect("subject world=3 has no record for range=0.1, group_size=10" in r.stderr,
               "missing cell message: " + r.stderr)
        bad = os.path.join(tmp, "bad.csv")
        with open(bad, "w") as f:
            f.write("\n".join(lines[:3] + [lines[3].replace(",51.7,", ",n/a,")] + lines[4:]) +
                    "\n")
        r = run([opts.vehicles, "analyze", bad, "--dv", "participation", "--within",
                 "range,group_size", "--subject", "world"])
        expect(r.returncode == 1 and bad + ":4: column participation: expected a finite number, "
               "found \"n/a\"" in r.stderr, "non-numeric: %d %s" % (r.returncode, r.stderr))
    r = run(analyze_a(opts, dv="nope"))
    expect(r.returncode == 1 and "no column \"nope\"" in r.stderr, "missing column: " + r.stderr)
    r = run(analyze_a(opts, "--contrast", "range"))
    expect(r.returncode == 2 and "--contrast" in r.stderr, "bad contrast: " + r.stderr)
    r = run([opts.vehicles, "analyze", data(opts, "dataset_a.csv"), "--dv", "participation"])
    expect(r.returncode == 2, "missing --within: exit %d" % r.returncode)


def check_analyze_spec(opts):
    """--spec reads the "analysis" entry of an experiment file."""
    with tempfile.TemporaryDirectory() as tmp:
        spec = os.path.join(tmp, "experiment.json")
        with open(spec, "w") as f:
            json.dump({"analysis": [
                {"dv": "participation", "within": ["range", "group_size"], "subject": "world",
                 "contrasts": [{"factor": "range", "type": "vs_control"}]},
                {"dv": "unanimous", "within": ["range", "group_size"], "subject": "world"}]}, f)
        r = run([opts.vehicles, "analyze", data(opts, "dataset_a.csv"), "--spec", spec])
        expect(r.returncode == 0, "analyze --spec failed: " + r.stderr)
        expect("ANOVA of participation" in r.stdout and "ANOVA of unanimous" in r.stdout,
               "both analyses printed")
        with open(spec, "w") as f:
            json.dump({"analysis": [{"dv": "participation", "within": ["range"],
                                     "subject": "world", "contrast": []}]}, f)
        r = run([opts.vehicles, "analyze", data(opts, "dataset_a.csv"), "--spec", spec])
        expect(r.returncode == 1 and "/analysis/0/contrast" in r.stderr,
               "unknown key: %d %s" % (r.returncode, r.stderr))


def check_plot(opts):
    """The SVGs parse as XML and hold the expected bars, points and error bars."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "figures")
        r = run([opts.vehicles, "plot", data(opts, "dataset_a.csv"), "--out", out,
                 "--measure", "participation", "--x", "range", "--lines", "group_size",
                 "--outcome", "unanimous", "--by", "range,group_size", "--categories", "1,0"])
        expect(r.returncode == 0, "plot failed: " + r.stderr)
        files = sorted(os.listdir(out))
        expect(files == ["participation_by_range_and_group_size.svg",
                         "unanimous_by_range_group_size.svg"], "files: %s" % files)

        def elements(name, tag, cls):
            root = ET.parse(os.path.join(out, name)).getroot()
            expect(root.tag == SVG + "svg", "root is " + root.tag)
            return [e for e in root.iter(SVG + tag) if e.get("class") == cls]

        lines = "participation_by_range_and_group_size.svg"
        expect(len(elements(lines, "circle", "point")) == 6, "6 points")
        expect(len(elements(lines, "line", "errorbar")) == 6, "6 error bars")
        expect(len(elements(lines, "line", "errorbar-cap")) == 12, "12 caps")
        expect(len(elements(lines, "polyline", "series")) == 2, "2 series")
        bars = elements("unanimous_by_range_group_size.svg", "rect", "bar")
        # dataset a: unanimous is always 1 at range inf (one segment), mixed elsewhere.
        inf = [b for b in bars if b.get("data-factor") == "range" and b.get("data-level") == "inf"]
        expect(len(inf) == 1 and inf[0].get("data-category") == "1", "range inf bar")
        for factor, levels in [("range", 3), ("group_size", 2)]:
            heights = {}
            for b in bars:
                if b.get("data-factor") == factor:
                    level = b.get("data-level")
                    heights[level] = heights.get(level, 0) + float(b.get("height"))
            expect(len(heights) == levels and all(abs(h - heights[next(iter(heights))]) < 0.05
                                                 for h in heights.values()),
                   "every bar of %s is 100%%: %r" % (factor, heights))
    r = run([opts.vehicles, "plot", data(opts, "dataset_a.csv"), "--out", tmp])
    expect(r.returncode == 2, "nothing to plot: exit %d" % r.returncode)
    r = run([opts.vehicles, "plot", data(opts, "dataset_a.csv"), "--out", tmp, "--by", "range"])
    expect(r.returncode == 1 and "no column \"outcome\"" in r.stderr, "no outcome: " + r.stderr)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--vehicles", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("check")
    opts = parser.parse_args()
    check = globals().get("check_" + opts.check)
    if check is None:
        fail("unknown check " + opts.check)
    check(opts)
    print("ok")


if __name__ == "__main__":
    main()
