"""Runs examples/python/tour.py as a user would (from the source tree, the build's module on
PYTHONPATH) into a fresh --out folder and checks that it exits 0 and writes its figures (PNG
files of a sensible size) and the mobbing sweep's 60 runs. Exit 77 (skipped) without
matplotlib."""
import argparse
import csv
import os
import shutil
import struct
import subprocess
import sys

parser = argparse.ArgumentParser()
parser.add_argument("--source", required=True)
parser.add_argument("--out", required=True)
args = parser.parse_args()

try:
    import matplotlib  # noqa: F401
except ImportError:
    print("skipped: the tour needs python3-matplotlib")
    sys.exit(77)

shutil.rmtree(args.out, ignore_errors=True)
done = subprocess.run([sys.executable, os.path.join("examples", "python", "tour.py"),
                       "--out", args.out, "--jobs", "2"],
                      cwd=args.source, capture_output=True, text=True, timeout=240)
sys.stdout.write(done.stdout)
sys.stderr.write(done.stderr)
failures = []
if done.returncode != 0:
    failures.append("tour.py exited %d" % done.returncode)
if "tour done" not in done.stdout:
    failures.append("tour.py did not reach its end")

for name in ("trajectory.png", "compare.png", "mobbing.png"):
    path = os.path.join(args.out, name)
    if not os.path.isfile(path):
        failures.append("%s: not written" % path)
        continue
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        failures.append("%s: not a PNG file" % path)
        continue
    width, height = struct.unpack(">II", head[16:24])
    if width < 300 or height < 200 or os.path.getsize(path) < 10000:
        failures.append("%s: %d x %d pixels, %d bytes: too small to be the figure"
                        % (path, width, height, os.path.getsize(path)))

runs = os.path.join(args.out, "mobbing", "runs.csv")
if os.path.isfile(runs):
    with open(runs, newline="") as f:
        count = sum(1 for _ in csv.DictReader(f))
    if count != 60:
        failures.append("%s: %d runs, expected 60" % (runs, count))
else:
    failures.append("%s: not written" % runs)
if not os.path.isfile(os.path.join(args.out, "compare", "compare.txt")):
    failures.append("the comparison's compare.txt: not written")

for failure in failures:
    print("FAIL:", failure)
sys.exit(1 if failures else 0)
