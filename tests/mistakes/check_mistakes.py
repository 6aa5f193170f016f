#!/usr/bin/env python3
"""The table of realistic mistakes: every folder under cases/ holds the files of one mistake and
a case.json that says how to run it and what its error must say.

    check_mistakes.py --vehicles BIN --source DIR [--case NAME ...] [--show]

Each case runs in a copy of its folder (with configs/ linked to the repository's configs, so that
a document can name "configs/robots/epuck.json"). Per case it checks the exit code, that one line
of stderr names the file and JSON pointer of the mistake (or, for a command-line mistake, the
option), and that this line says what was expected, what was found and the suggestion; for a
mistake in an included document, the "included from" lines after it. The faulty document is also
given to the JSON Schema (`vehicles schema`, Draft 7), whose verdict must be the case's
"schema_rejects"; the case's other documents must pass the schema.

A case with "known_failing" is reported as XFAIL when it fails and makes the test fail when it
passes (remove the marker then). Exits 0 when every other case passes. Needs the standard library
and jsonschema (Debian's python3-jsonschema).

case.json:
    title           the mistake, as a newcomer makes it
    kind            vehicle, robot model, scenario, experiment, analysis spec, percept script,
                    cross-document or command line
    command         the arguments after `vehicles`, run in the case's copy; {out} is a path there
                    that does not exist yet, {source} the repository
    exit            the exit code
    error           what the error line must say (or a list of them, each on its own line):
                      file, pointer     where the mistake is written ("" is the document root)
                      expected, found   substrings of "expected ..." and of "found ..." (or
                                        lists of wordings that say the same, any one of them)
                      suggestion        the word of "(did you mean "x"?)", when there is one
                      included_from     [[file, pointer], ...]: the lines after the error line,
                                        "  included from FILE at POINTER", innermost first
                      warning           instead of expected and found: a "warning: ..." line
                                        that holds this
                    or, for a mistake on the command line, "option" (the word the line must
                    name) with expected, found, suggestion or "message" (a substring)
    document        the file that holds the mistake, when not error.file
    schema_rejects  whether the JSON Schema alone must reject that document (true or false), or
                    null when the mistake is in no document
    also_says       optional: substrings stderr must hold besides the error lines (e.g. the count
                    of the errors past the cap)
    writes_nothing  optional: {out} must not exist afterwards
    known_failing   optional: why the case fails today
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

import jsonschema

KINDS = ["vehicle", "robot model", "scenario", "experiment", "analysis spec", "percept script",
         "cross-document", "command line"]
MINIMUM_CASES = 40

# FILE: at POINTER: REST, where REST is "expected ..., found ..." or "warning: ...".
LOCATED = re.compile(r"^(?P<file>.+?): at (?P<pointer>.+?): (?P<rest>.*)$")
# The chain of inclusion after an error line: "  included from world.json at /vehicle".
INCLUDED = re.compile(r"^\s+included from (?P<file>.+) at (?P<pointer>\S*)\s*$")


class CaseFailure(Exception):
    """One part of a case that did not hold: which part, and why."""

    def __init__(self, part, detail):
        super().__init__("%s: %s" % (part, detail))
        self.part = part
        self.detail = detail


def load_case(folder):
    with open(os.path.join(folder, "case.json")) as f:
        case = json.load(f)
    name = os.path.basename(folder)
    for key in ("title", "kind", "command", "exit", "error", "schema_rejects"):
        if key not in case:
            raise SystemExit("%s: case.json lacks %r" % (name, key))
    if case["kind"] not in KINDS:
        raise SystemExit("%s: unknown kind %r (one of %s)" % (name, case["kind"], KINDS))
    # "error" is one error or a list of them (several mistakes in one file: each is reported).
    case["errors"] = case["error"] if isinstance(case["error"], list) else [case["error"]]
    if case["schema_rejects"] is not None and "document" not in case and \
            "file" not in case["errors"][0]:
        raise SystemExit("%s: a document case needs \"document\" or error.file" % name)
    return case


def substitute(word, workdir, source):
    return word.replace("{out}", os.path.join(workdir, "out")).replace("{source}", source)


def same_file(reported, expected, workdir):
    """Whether the file named in a message is the expected one (relative to the case's copy)."""
    def normal(path):
        return os.path.normpath(os.path.join(workdir, path))
    a, b = normal(reported), normal(expected)
    return a == b or os.path.realpath(a) == os.path.realpath(b)


def pointer_text(pointer):
    return "the document root" if pointer == "" else pointer


def holds(text, wanted):
    """Whether text holds the wanted substring (None: anything; a list: any one of them, for
    wordings that say the same)."""
    if wanted is None:
        return True
    if isinstance(wanted, list):
        return any(w in text for w in wanted)
    return wanted in text


def says_expected_and_found(rest, expected, found):
    """Whether "expected E, found F" holds both substrings, each in its own part. The split
    between the two parts is tried at every ", found " (either part may itself hold commas)."""
    if not rest.startswith("expected "):
        return False
    body = rest[len("expected "):]
    splits = [m.start() for m in re.finditer(re.escape(", found "), body)]
    for at in splits:
        left, right = body[:at], body[at + len(", found "):]
        if holds(left, expected) and holds(right, found):
            return True
    return False


def suggests(line, word):
    return re.search(r'did you mean "?%s"?\?' % re.escape(word), line) is not None


def chain_after(lines, index):
    """The "included from" entries on the lines after lines[index]."""
    chain = []
    for line in lines[index + 1:]:
        m = INCLUDED.match(line)
        if not m:
            break
        chain.append((m.group("file"), m.group("pointer")))
    return chain


def without_prefix(line):
    """The line without a leading "error: " (a form the messages may take)."""
    return line[len("error: "):] if line.startswith("error: ") else line


def check_located_error(error, lines, workdir):
    """A mistake in a document: the line naming its file and pointer, then the parts on it."""
    wanted_pointer = pointer_text(error["pointer"])
    at_place = []
    for i, line in enumerate(lines):
        m = LOCATED.match(without_prefix(line))
        if m and same_file(m.group("file"), error["file"], workdir) and \
                m.group("pointer") == wanted_pointer:
            at_place.append((i, line, m.group("rest")))
    if not at_place:
        located = [LOCATED.match(without_prefix(l)) for l in lines]
        in_file = [m.group("pointer") for m in located
                   if m and same_file(m.group("file"), error["file"], workdir)]
        if in_file:
            raise CaseFailure("pointer", "no error line at %s in %s (its lines are at: %s)" % (
                wanted_pointer, error["file"], ", ".join(in_file)))
        raise CaseFailure("file", "no error line names %s at %s" % (error["file"],
                                                                      wanted_pointer))
    # Several lines may name the place; one of them must hold every part.
    problems = []
    for i, line, rest in at_place:
        problem = None
        if "warning" in error:
            if not rest.startswith("warning: ") or not holds(rest, error["warning"]):
                problem = ("warning", "not a warning saying %r" % error["warning"])
        elif not says_expected_and_found(rest, error.get("expected"), None):
            problem = ("expected", "not \"expected ...%s..., found ...\"" % error.get("expected"))
        elif not says_expected_and_found(rest, error.get("expected"), error.get("found")):
            problem = ("found", "not \"..., found ...%s...\"" % error.get("found"))
        elif error.get("suggestion") and not suggests(line, error["suggestion"]):
            problem = ("suggestion", "no (did you mean \"%s\"?)" % error["suggestion"])
        elif "included_from" in error:
            chain = chain_after(lines, i)
            wanted = [tuple(entry) for entry in error["included_from"]]
            matches = len(chain) == len(wanted) and all(
                same_file(f, wf, workdir) and p == wp for (f, p), (wf, wp) in zip(chain, wanted))
            if not matches:
                problem = ("included_from", "the chain after the line is %s, not %s" % (
                    chain, ["included from %s at %s" % w for w in wanted]))
        if problem is None:
            return line
        problems.append(problem)
    raise CaseFailure(*problems[0])


def check_option_error(error, lines):
    """A mistake on the command line: the line naming the option, then the parts on it."""
    option = error["option"]
    named = [l for l in lines if re.search(r"(^|[\s:\"])%s($|[\s:\"=,;?)])" % re.escape(option),
                                           l)]
    if not named:
        raise CaseFailure("option", "no line names %s" % option)
    problems = []
    for line in named:
        problem = None
        if "message" in error and not holds(line, error["message"]):
            problem = ("message", "does not say %r" % error["message"])
        elif "expected" in error or "found" in error:
            rest = line[line.find("expected "):] if "expected " in line else ""
            if not says_expected_and_found(rest, error.get("expected"), None):
                problem = ("expected", "not \"expected ...%s..., found ...\"" %
                           error.get("expected"))
            elif not says_expected_and_found(rest, error.get("expected"), error.get("found")):
                problem = ("found", "not \"..., found ...%s...\"" % error.get("found"))
        if problem is None and error.get("suggestion") and not suggests(line, error["suggestion"]):
            problem = ("suggestion", "no (did you mean %s?)" % error["suggestion"])
        if problem is None:
            return line
        problems.append(problem)
    raise CaseFailure(*problems[0])


def schema_verdicts(case, folder, validator):
    """The schema's verdict on the faulty document (must be the case's), and on the others
    (each must pass)."""
    if case["schema_rejects"] is None:
        documents = []
    else:
        documents = [case.get("document", case["errors"][0].get("file"))]
    faulty = documents[0] if documents else None
    for path in sorted(glob.glob(os.path.join(folder, "**", "*.json"), recursive=True)):
        relative = os.path.relpath(path, folder)
        if relative == "case.json" or relative == faulty:
            continue
        with open(path) as f:
            doc = json.load(f)
        errors = list(validator.iter_errors(doc))
        if errors:
            raise CaseFailure("schema", "rejects the correct document %s: %s" % (
                relative, best_message(errors)))
    if faulty is None:
        return
    try:
        with open(os.path.join(folder, faulty)) as f:
            doc = json.load(f)
        errors = list(validator.iter_errors(doc))
    except ValueError:
        errors = ["not JSON"]  # (no schema accepts a document that does not parse)
    rejected = bool(errors)
    if rejected != case["schema_rejects"]:
        raise CaseFailure("schema_rejects", "the schema %s %s (the case says schema_rejects: %s)"
                          % ("rejects" if rejected else "accepts", faulty,
                             json.dumps(case["schema_rejects"])) +
                          (": " + best_message(errors) if rejected else ""))


def best_message(errors):
    if errors == ["not JSON"]:
        return "not JSON"
    best = jsonschema.exceptions.best_match(errors)
    return "%s at /%s" % (best.message[:200], "/".join(str(p) for p in best.absolute_path))


def run_case(folder, opts, validator):
    """Runs one case; returns (the error line found, stderr) or raises CaseFailure."""
    case = load_case(folder)
    with tempfile.TemporaryDirectory(prefix="mistake-") as tmp:
        workdir = os.path.join(tmp, os.path.basename(folder))
        shutil.copytree(folder, workdir)
        os.symlink(os.path.join(opts.source, "configs"), os.path.join(workdir, "configs"))
        args = [substitute(word, workdir, opts.source) for word in case["command"]]
        try:
            r = subprocess.run([opts.vehicles] + args, cwd=workdir, capture_output=True,
                               text=True, timeout=300)
        except subprocess.TimeoutExpired:
            raise CaseFailure("exit", "no end within 300 s")
        stderr = r.stderr
        try:
            if r.returncode != case["exit"]:
                raise CaseFailure("exit", "exit %d, not %d" % (r.returncode, case["exit"]))
            lines = stderr.splitlines()
            found = []
            for error in case["errors"]:
                if "option" in error:
                    found.append(check_option_error(error, lines))
                else:
                    found.append(check_located_error(error, lines, workdir))
            line = found[0]
            for text in case.get("also_says", []):
                if text not in stderr:
                    raise CaseFailure("also_says", "stderr does not say %r" % text)
            if case.get("writes_nothing") and os.path.exists(os.path.join(workdir, "out")):
                raise CaseFailure("writes_nothing", "the command wrote {out}")
            schema_verdicts(case, folder, validator)
        except CaseFailure as failure:
            failure.stderr = stderr
            raise
        return line, stderr


def indented(text):
    return "\n".join("      | " + l for l in text.rstrip("\n").splitlines()) or "      | (empty)"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--vehicles", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--case", action="append", help="run only this case (folder name)")
    parser.add_argument("--show", action="store_true", help="print every case's stderr")
    opts = parser.parse_args()
    opts.vehicles = os.path.abspath(opts.vehicles)
    opts.source = os.path.abspath(opts.source)

    r = subprocess.run([opts.vehicles, "schema"], capture_output=True, text=True)
    if r.returncode != 0:
        print("FAIL: vehicles schema: " + r.stderr)
        return 1
    schema = json.loads(r.stdout)
    jsonschema.Draft7Validator.check_schema(schema)
    validator = jsonschema.Draft7Validator(schema)

    here = os.path.dirname(os.path.abspath(__file__))
    folders = sorted(f for f in glob.glob(os.path.join(here, "cases", "*")) if os.path.isdir(f))
    if opts.case:
        folders = [f for f in folders if os.path.basename(f) in opts.case]
    kinds = {}
    passed, xfail, failed, xpass = [], [], [], []
    for folder in folders:
        name = os.path.basename(folder)
        case = load_case(folder)
        kinds[case["kind"]] = kinds.get(case["kind"], 0) + 1
        known = case.get("known_failing")
        try:
            line, stderr = run_case(folder, opts, validator)
        except CaseFailure as failure:
            report = "%s [%s] %s\n    %s failed: %s\n    stderr:\n%s" % (
                name, case["kind"], case["title"], failure.part, failure.detail,
                indented(getattr(failure, "stderr", "")))
            (xfail if known else failed).append(report + (
                "\n    known failing: " + known if known else ""))
            continue
        if known:
            xpass.append("%s: passes now; remove its \"known_failing\": %s\n    line: %s" % (
                name, known, line))
        else:
            passed.append(name)
        if opts.show:
            print("%s [%s]\n%s" % (name, case["kind"], indented(stderr)))

    for name in passed:
        print("PASS", name)
    for report in xfail:
        print("XFAIL", report)
    for report in xpass:
        print("XPASS", report)
    for report in failed:
        print("FAIL", report)
    print("\n%d cases: %d pass, %d known failing, %d fail, %d pass although marked known "
          "failing" % (len(folders), len(passed), len(xfail), len(failed), len(xpass)))
    print("by kind: " + ", ".join("%s %d" % (k, kinds.get(k, 0)) for k in KINDS))
    ok = not failed and not xpass
    if not opts.case:
        if len(folders) < MINIMUM_CASES:
            print("FAIL: only %d cases (at least %d)" % (len(folders), MINIMUM_CASES))
            ok = False
        missing = [k for k in KINDS if not kinds.get(k)]
        if missing:
            print("FAIL: no case of kind " + ", ".join(missing))
            ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
