#!/usr/bin/env python3
"""A time-boxed libFuzzer run of one fuzz target over a scratch copy of its seed corpus.

Fails, naming the input libFuzzer saved, on any finding: a crash or sanitizer report, an
exception the target does not expect, a hang (-timeout) or memory past -rss_limit_mb. Prints
the run's executions (libFuzzer's final stats) either way.

Seeds: for the documents target every JSON under configs/ and every malformed case of
tests/core/malformed_cases.h (printed by dump_malformed); for the cli target the `vehicles`
command lines in the code blocks of README.md and docs/*.md and in the subcommands' --help
footers, one argument a line.
"""
import argparse
import glob
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path


def document_seeds(source, dump_malformed):
    seeds = {}
    configs = source / "configs"
    for path in sorted(configs.rglob("*.json")):
        name = "_".join(path.relative_to(configs).with_suffix("").parts)
        seeds["config_" + name] = path.read_bytes()
    cases = json.loads(subprocess.run([dump_malformed], check=True, capture_output=True).stdout)
    for i, case in enumerate(cases):
        seeds[f"malformed_{i:02d}"] = case["text"].encode()
    return seeds


def command_lines(text, source):
    """The argument lists of the `vehicles` commands in shell text: continued lines joined,
    comments, prompts and redirections dropped, `a && b` split, [optional] brackets removed,
    globs expanded in the source folder."""
    found = []
    for line in text.replace("\\\n", " ").splitlines():
        line = line.strip()
        if line.startswith("$ "):
            line = line[2:]
        line = re.sub(r"\s{2,}\(.*\)$", "", line)  # a footer's trailing "(remark)"
        try:
            words = shlex.split(line, comments=True)
        except ValueError:
            continue
        command, redirected = [], False
        for word in words + ["&&"]:
            if word == "&&":
                if len(command) > 1 and command[0] == "vehicles":
                    found.append(command[1:])
                command, redirected = [], False
            elif word in (">", ">>", "2>", "|"):
                redirected = True  # the words after it are not arguments
            elif not redirected:
                word = word.strip("[]")
                # (a glob as the shell expands it in the source folder, the working folder)
                command += sorted(glob.glob(word, root_dir=source)) or [word]
    return found


def cli_seeds(source, vehicles):
    commands = []
    for document in [source / "README.md"] + sorted((source / "docs").glob("*.md")):
        text = document.read_text()
        blocks = re.findall(r"^```[a-z]*\n(.*?)^```", text, flags=re.S | re.M)
        commands += [c for block in blocks for c in command_lines(block, source)]
    top = subprocess.run([vehicles, "--help"], capture_output=True, text=True).stdout
    subcommands = re.findall(r"^  (\w+)\s", top.split("Subcommands:")[-1], flags=re.M)
    if not subcommands:
        sys.exit(f"run_fuzz: no subcommands in the output of {vehicles} --help")
    for sub in subcommands:
        commands.append([sub, "--help"])
        helptext = subprocess.run([vehicles, sub, "--help"], capture_output=True, text=True).stdout
        if "Examples:" in helptext:
            commands += command_lines(helptext.split("Examples:", 1)[1], source)
    commands.append([])
    unique = []
    for c in commands:
        if c not in unique:
            unique.append(c)
    return {f"argv_{i:02d}": "".join(a + "\n" for a in c).encode() for i, c in enumerate(unique)}


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--fuzzer", required=True, help="the libFuzzer executable")
    parser.add_argument("--target", required=True, choices=["documents", "cli"])
    parser.add_argument("--source", required=True, type=Path)
    parser.add_argument("--scratch", required=True, type=Path, help="emptied, then used")
    parser.add_argument("--dump-malformed", help="documents: the dump_malformed executable")
    parser.add_argument("--vehicles", help="cli: the vehicles executable")
    parser.add_argument("--seconds", type=int, default=30)
    args = parser.parse_args()

    shutil.rmtree(args.scratch, ignore_errors=True)
    corpus, artifacts = args.scratch / "corpus", args.scratch / "artifacts"
    corpus.mkdir(parents=True)
    artifacts.mkdir()
    if args.target == "documents":
        seeds = document_seeds(args.source, args.dump_malformed)
    else:
        seeds = cli_seeds(args.source, args.vehicles)
    for name, data in seeds.items():
        (corpus / name).write_bytes(data)

    command = [args.fuzzer, str(corpus), f"-max_total_time={args.seconds}", "-timeout=10",
               "-rss_limit_mb=2048", "-max_len=65536", "-print_final_stats=1",
               f"-artifact_prefix={artifacts}/"]
    print("run_fuzz:", " ".join(command), f"({len(seeds)} seeds)", flush=True)
    log_path = args.scratch / "fuzz.log"
    # The source folder as working folder: the cli seeds' example paths exist there (nothing is
    # written: artifacts go to the scratch folder). VEHICLES_FUZZ_SCRATCH: where the documents
    # target writes its inputs.
    env = dict(os.environ, VEHICLES_FUZZ_SCRATCH=str(args.scratch))
    with open(log_path, "wb") as log:
        code = subprocess.run(command, cwd=args.source, env=env, stdout=log,
                              stderr=subprocess.STDOUT).returncode
    log = log_path.read_text(errors="replace")

    stats = dict(re.findall(r"^stat::(\w+):\s*(\S+)", log, flags=re.M))
    done = re.search(r"^Done (\d+) runs in (\d+) second", log, flags=re.M)
    print(f"run_fuzz: {args.target}: {stats.get('number_of_executed_units', '?')} executions"
          f" in {done.group(2) if done else '?'} s"
          f" ({stats.get('average_exec_per_sec', '?')}/s), "
          f"{stats.get('new_units_added', '?')} new inputs, "
          f"slowest input {stats.get('slowest_unit_time_sec', '?')} s, "
          f"peak RSS {stats.get('peak_rss_mb', '?')} MB")

    found = sorted(p for p in artifacts.iterdir())
    if code == 0 and not found:
        return 0
    print("\n".join(log.splitlines()[-80:]))  # the report, with the sanitizer's stack
    print(f"run_fuzz: {args.target}: a finding (libFuzzer exit code {code}); full log {log_path}")
    for p in found:
        print(f"run_fuzz: the input: {p} (replay: {args.fuzzer} {p}; keep it in "
              f"tests/fuzz/regressions/{args.target}/ once fixed)")
    return 1


if __name__ == "__main__":
    sys.exit(main())
