#!/usr/bin/env python3
"""The sweep on a real scheduler: examples/cluster/ run for real, compared with one machine.

    check_cluster.py slurm    --vehicles BIN --source DIR --work DIR
    check_cluster.py parallel --vehicles BIN --source DIR --work DIR

slurm: starts munged, slurmctld and slurmd on localhost (loopback ports, every file under
--work, no systemd), submits the mobbing sweep with examples/cluster/submit.sh as a 3-task
array and its dependent merge, waits for both, and compares the merged folder with the same
sweep run on one machine. Then it cuts one shard's journal short (a shard killed mid-way) and
resubmits that task alone as examples/cluster/README.md says: refused without
VEHICLES_SHARDS, completed with it, merged again and compared again. Needs root (slurmd) and
Debian's slurm-wlm and munge.

parallel: runs examples/cluster/parallel.sh with 3 shards and compares likewise; then cuts
one shard's journal short, runs the same command again and compares again. Needs Debian's
parallel.

Every output file must equal the one-machine run's byte for byte, except timing.csv and
manifest.json (wall-clock figures) and journal.jsonl, whose records are in completion order
and carry each run's wall seconds (and a checksum over them): its header must be equal, and
its records equal run by run once wall_s and check are set aside. --work is cleared first
(only if this check made it). Exits 0 after printing "ok: CHECK", 1 with the reason (and,
for slurm, the daemons' and jobs' logs) otherwise; never skips. Standard library only.
"""
import argparse
import ctypes
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SHARDS = 3
EXPERIMENT = os.path.join("configs", "mobbing", "experiment.json")
# The output folder, relative to each run's working directory: the same string for the
# one-machine run and the cluster's, since analysis.txt and analysis.json name the runs.csv
# they analysed by the path the sweep was given.
OUT = "mobbing"
WALL_CLOCK = {"timing.csv", "manifest.json"}
# The fields of a journal record that differ from one sweep to the next: the run's wall seconds
# and the record's checksum, which covers them.
VOLATILE = ("wall_s", "check")
MARKER = ".check_cluster"
LIMIT_S = 540
START = time.monotonic()


class Failure(Exception):
    pass


def say(message):
    print("[%6.1f s] %s" % (time.monotonic() - START, message), flush=True)


def expect(condition, message):
    if not condition:
        raise Failure(message)


def run(args, timeout, **kw):
    """Runs a command to completion within timeout seconds; its output is captured."""
    if "input" not in kw:
        kw["stdin"] = subprocess.DEVNULL
    try:
        return subprocess.run(args, capture_output=True, text=True, timeout=timeout, **kw)
    except subprocess.TimeoutExpired as e:
        raise Failure("%s did not finish within %d s\n%s%s" % (
            " ".join(args), timeout, _text(e.stdout), _text(e.stderr)))


def _text(data):
    if data is None:
        return ""
    return data.decode(errors="replace") if isinstance(data, bytes) else data


def clean_env():
    """This environment without the variables that would steer Slurm's commands or the example
    scripts elsewhere (e.g. SBATCH_PARTITION, or SLURM_* when this runs inside a real job)."""
    prefixes = ("SLURM_", "SBATCH_", "SQUEUE_", "SINFO_", "SCANCEL_", "SCONTROL_", "VEHICLES")
    return {k: v for k, v in os.environ.items() if not k.startswith(prefixes)}


def tail(path, lines=150):
    try:
        with open(path, errors="replace") as f:
            content = f.read().splitlines()
    except OSError as e:
        return "(cannot read: %s)" % e.strerror
    if len(content) > lines:
        return "(last %d of %d lines)\n%s" % (lines, len(content), "\n".join(content[-lines:]))
    return "\n".join(content) if content else "(empty)"


# --- processes ---------------------------------------------------------------------------------

def become_subreaper():
    """Orphaned descendants (slurmstepd and the jobs it runs detach from slurmd) are re-parented
    to this process instead of init, so that at the end every process this check started,
    however indirectly, can be found and ended."""
    PR_SET_CHILD_SUBREAPER = 36
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def descendants(root):
    """The processes under root as (pid, state), state "Z" for a zombie."""
    children = {}
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % name) as f:
                stat = f.read()
        except OSError:
            continue
        # The command name, in parentheses, may hold spaces: the fields follow the last ")".
        fields = stat[stat.rindex(")") + 2:].split()
        children.setdefault(int(fields[1]), []).append((int(name), fields[0]))
    found, todo = [], [root]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child[0])
    return found


def command_of(pid):
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        return "?"


def end_strays():
    """Kills whatever still runs under this process, then reaps it and the zombies of the
    orphans it adopted (see become_subreaper); returns what was still running."""
    strays = [(pid, command_of(pid)) for pid, state in descendants(os.getpid()) if state != "Z"]
    for pid, _ in strays:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            break
        if pid == 0:
            if not descendants(os.getpid()):
                break
            time.sleep(0.05)
    return strays


class Daemon:
    def __init__(self, name, args, env, cwd, output, log=None):
        self.name, self.args, self.output, self.log = name, args, output, log
        with open(output, "wb") as out:
            # Its own session and process group: stopped as a group, and no terminal signals.
            # cwd: the work folder, which is how stop_leftovers knows its own daemons.
            self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=out,
                                         stderr=subprocess.STDOUT, env=env, cwd=cwd,
                                         start_new_session=True)

    def alive(self):
        return self.proc.poll() is None

    def stop(self):
        for sig, wait in ((signal.SIGTERM, 15), (signal.SIGKILL, 5)):
            try:
                os.killpg(self.proc.pid, sig)
            except ProcessLookupError:
                pass
            try:
                self.proc.wait(wait)
                return
            except subprocess.TimeoutExpired:
                say("%s did not stop on %s" % (self.name, signal.Signals(sig).name))

    def logs(self):
        text = "--- %s: %s\n--- its output (%s):\n%s\n" % (
            self.name, " ".join(self.args), self.output, tail(self.output))
        # munged in the foreground logs to its output, not to its --log-file.
        if self.log and os.path.exists(self.log):
            text += "--- its log (%s):\n%s\n" % (self.log, tail(self.log))
        return text


def free_ports(count):
    """Ports free on the loopback interface now. Another program may take one before the daemon
    binds it: the caller retries with new ports when a daemon reports the address in use."""
    sockets, ports = [], []
    try:
        for _ in range(count):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.bind(("127.0.0.1", 0))
            sockets.append(s)
            ports.append(s.getsockname()[1])
    finally:
        for s in sockets:
            s.close()
    return ports


# --- the work folder ---------------------------------------------------------------------------

def fresh_work(work):
    """Empties --work, which must be absent, empty or made by an earlier run of this check."""
    work = os.path.abspath(work)
    if os.path.isdir(work) and os.listdir(work):
        expect(os.path.exists(os.path.join(work, MARKER)),
               "--work %s is not empty and was not made by this check: not clearing it" % work)
        stop_leftovers(work)
        shutil.rmtree(work)
    os.makedirs(work, exist_ok=True)
    open(os.path.join(work, MARKER), "w").close()
    return work


LEFTOVER_NAMES = {"munged", "slurmctld", "slurmd", "slurmscriptd", "slurmstepd", "vehicles",
                  "parallel"}


def stop_leftovers(work):
    """Processes of an earlier run of this check that was killed before it could end them
    (ctest's SIGKILL, say): this check's daemons and jobs, known by their name and by their
    working directory or command line naming work. A shell that merely sits in work is not
    one of them."""
    ended = []
    for name in os.listdir("/proc"):
        if not name.isdigit() or int(name) == os.getpid():
            continue
        pid = int(name)
        try:
            with open("/proc/%d/comm" % pid) as f:
                comm = f.read().strip()
            cwd = os.readlink("/proc/%d/cwd" % pid)
        except OSError:
            continue
        if comm not in LEFTOVER_NAMES:
            continue
        command = command_of(pid)
        if cwd == work or cwd.startswith(work + os.sep) or work + os.sep in command:
            say("ending %d, left by an earlier run: %s" % (pid, command))
            try:
                os.kill(pid, signal.SIGKILL)
                ended.append(pid)
            except ProcessLookupError:
                pass
    # Gone (reaped by their parent) before their folder is removed and their ports reused.
    deadline = time.monotonic() + 10
    while any(os.path.exists("/proc/%d" % pid) for pid in ended):
        expect(time.monotonic() < deadline, "processes %s left by an earlier run do not end"
               % ended)
        time.sleep(0.1)


# --- comparing with one machine ----------------------------------------------------------------

def one_machine(opts, work):
    """The reference: the same sweep, one machine, both cores."""
    folder = os.path.join(work, "single")
    os.makedirs(folder)
    t = time.monotonic()
    r = run([opts.vehicles, "sweep", opts.experiment, "--out", OUT, "--jobs", "2", "--quiet"],
            timeout=120, cwd=folder)
    expect(r.returncode == 0, "the one-machine sweep failed (%d):\n%s%s" % (
        r.returncode, r.stdout[-3000:], r.stderr))
    say("one machine: vehicles sweep --jobs 2 in %.1f s" % (time.monotonic() - t))
    return os.path.join(folder, OUT)


def files_of(folder):
    return sorted(n for n in os.listdir(folder) if os.path.isfile(os.path.join(folder, n)))


def read_journal(path):
    with open(path, "rb") as f:
        lines = f.read().splitlines()
    expect(lines, "%s is empty" % path)
    header = json.loads(lines[0])
    records = {}
    for number, line in enumerate(lines[1:], 2):
        record = json.loads(line)
        expect("run" in record, "%s:%d: a record without run: %s" % (path, number,
                                                                     line[:200]))
        expect(record["run"] not in records, "%s:%d: run %s again" % (path, number,
                                                                      record["run"]))
        for key in VOLATILE:
            record.pop(key, None)
        records[record["run"]] = record
    return header, records


def first_difference(a, b):
    a_lines, b_lines = a.splitlines(), b.splitlines()
    for i, (x, y) in enumerate(zip(a_lines, b_lines)):
        if x != y:
            return "line %d:\n  one machine: %s\n  merged:      %s" % (
                i + 1, x[:300].decode(errors="replace"), y[:300].decode(errors="replace"))
    return "the first %d lines agree; one has %d lines, the other %d" % (
        min(len(a_lines), len(b_lines)), len(a_lines), len(b_lines))


def compare(reference, merged):
    """Every file of the one-machine folder against the merged one."""
    ref_files, got_files = files_of(reference), files_of(merged)
    expect(ref_files == got_files, "the merged folder %s holds other files than the one-machine "
           "run's %s:\n  only one machine: %s\n  only merged: %s" % (
               merged, reference, sorted(set(ref_files) - set(got_files)),
               sorted(set(got_files) - set(ref_files))))
    expect("runs.csv" in ref_files and "journal.jsonl" in ref_files,
           "no runs.csv or journal.jsonl in %s: %s" % (reference, ref_files))
    same = 0
    for name in ref_files:
        if name in WALL_CLOCK:
            continue
        a_path, b_path = os.path.join(reference, name), os.path.join(merged, name)
        if name == "journal.jsonl":
            a_header, a_records = read_journal(a_path)
            b_header, b_records = read_journal(b_path)
            expect(a_header == b_header, "journal headers differ:\n  one machine: %s\n  "
                   "merged:      %s" % (a_header, b_header))
            expect(sorted(a_records) == sorted(b_records),
                   "the journals hold different runs: %d and %d records" % (
                       len(a_records), len(b_records)))
            for run_id in sorted(a_records):
                expect(a_records[run_id] == b_records[run_id],
                       "journal record of run %s differs:\n  one machine: %s\n  merged:      %s"
                       % (run_id, json.dumps(a_records[run_id])[:400],
                          json.dumps(b_records[run_id])[:400]))
            continue
        with open(a_path, "rb") as a, open(b_path, "rb") as b:
            a_bytes, b_bytes = a.read(), b.read()
        expect(a_bytes == b_bytes, "%s differs between %s and %s: %s" % (
            name, reference, merged, first_difference(a_bytes, b_bytes)))
        same += 1
    # Not a tautology of two empty sweeps: the journal has every run, runs.csv a row for each.
    _, records = read_journal(os.path.join(reference, "journal.jsonl"))
    with open(os.path.join(reference, "runs.csv"), "rb") as f:
        rows = len(f.read().splitlines()) - 1
    expect(records and rows == len(records), "runs.csv has %d rows for %d journal records" % (
        rows, len(records)))
    say("compared with one machine: %d files byte for byte, journal.jsonl record by record "
        "(%d runs, but %s); not compared: %s" % (same, len(records), " and ".join(VOLATILE),
                                                 ", ".join(sorted(WALL_CLOCK))))
    return len(records)


def check_shards(merged, runs):
    """Each shard folder holds its own runs only (id % n == i), all of them."""
    for i in range(SHARDS):
        header, records = read_journal(os.path.join(merged, "shard-%d" % i, "journal.jsonl"))
        expect(header.get("shard") == [i, SHARDS], "shard-%d's journal is of shard %s" % (
            i, header.get("shard")))
        want = [r for r in range(runs) if r % SHARDS == i]
        expect(sorted(records) == want, "shard-%d holds runs %s, not %s" % (
            i, sorted(records)[:20], want[:20]))


# --- slurm -------------------------------------------------------------------------------------

SLURM_TOOLS = ["munged", "munge", "unmunge", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo",
               "scontrol", "scancel"]
TERMINAL = {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "OUT_OF_MEMORY",
            "PREEMPTED", "BOOT_FAIL", "DEADLINE", "REVOKED", "SPECIAL_EXIT"}


def node_line(work):
    """The NodeName line from what slurmd detects (`slurmd -C`), named localhost."""
    keys = ["CPUs", "Boards", "SocketsPerBoard", "CoresPerSocket", "ThreadsPerCore", "RealMemory"]
    r = run(["slurmd", "-C"], timeout=30, cwd=work)
    found = dict(re.findall(r"(\w+)=(\S+)", r.stdout)) if r.returncode == 0 else {}
    if all(k in found for k in keys):
        hardware = " ".join("%s=%s" % (k, found[k]) for k in keys)
    else:
        say("slurmd -C gave no hardware line (%d: %s); using os.cpu_count() and 1 GB"
            % (r.returncode, (r.stdout + r.stderr).strip()[:200]))
        hardware = "CPUs=%d RealMemory=1000" % (os.cpu_count() or 1)
    return "NodeName=localhost NodeAddr=127.0.0.1 NodeHostname=localhost %s State=UNKNOWN" % (
        hardware)


def slurm_conf(work, munge_socket, ctld_port, slurmd_port, node):
    d = lambda *p: os.path.join(work, *p)  # noqa: E731
    return "\n".join([
        "# A one-node cluster on the loopback interface, written by check_cluster.py.",
        "ClusterName=test",
        "SlurmctldHost=localhost(127.0.0.1)",
        "SlurmctldPort=%d" % ctld_port,
        "SlurmdPort=%d" % slurmd_port,
        # Bind to the configured (loopback) addresses, not to every interface.
        "CommunicationParameters=NoInAddrAny,NoCtldInAddrAny",
        "SlurmUser=root",
        "SlurmdUser=root",
        "AuthType=auth/munge",
        "CredType=cred/munge",
        # Our munged, not the system's (if any).
        "AuthInfo=socket=%s" % munge_socket,
        "MpiDefault=none",
        # No cgroups: their plugins want a cgroup tree delegated to Slurm (systemd), which a
        # container or a CI runner may not give.
        "ProctrackType=proctrack/linuxproc",
        "TaskPlugin=task/none",
        "JobAcctGatherType=jobacct_gather/none",
        "AccountingStorageType=accounting_storage/none",
        "JobCompType=jobcomp/none",
        "SelectType=select/cons_tres",
        "SelectTypeParameters=CR_CPU",
        # A node that was down comes back when its slurmd registers with a valid configuration.
        "ReturnToService=2",
        # Keep finished jobs' records (default 300 s) for as long as the check may look at them.
        "MinJobAge=3600",
        "MailProg=/bin/true",
        "StateSaveLocation=%s" % d("state"),
        "SlurmdSpoolDir=%s" % d("spool"),
        "SlurmctldPidFile=%s" % d("run", "slurmctld.pid"),
        "SlurmdPidFile=%s" % d("run", "slurmd.pid"),
        "SlurmctldLogFile=%s" % d("log", "slurmctld.log"),
        "SlurmdLogFile=%s" % d("log", "slurmd.log"),
        "SlurmctldDebug=info",
        "SlurmdDebug=info",
        node,
        "PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP",
        ""])


class Cluster:
    """munged, slurmctld and slurmd for one check; stop() ends them all."""

    def __init__(self, work):
        self.work = work
        self.daemons = []
        self.socket_dir = None
        self.conf = os.path.join(work, "slurm.conf")
        self.env = clean_env()
        self.env["SLURM_CONF"] = self.conf

    def logs(self):
        return "".join(d.logs() for d in self.daemons)

    def start(self):
        expect(not any(c.isspace() for c in self.work),
               "slurm.conf cannot name paths with spaces: give a --work without them, not %r"
               % self.work)
        for sub in ("state", "spool", "run", "log", "munge"):
            os.makedirs(os.path.join(self.work, sub), exist_ok=True)
        self.start_munged()
        for attempt in range(1, 4):
            ctld_port, slurmd_port = free_ports(2)
            with open(self.conf, "w") as f:
                f.write(slurm_conf(self.work, self.munge_socket, ctld_port, slurmd_port,
                                   node_line(self.work)))
            say("slurm.conf: ports %d (slurmctld) and %d (slurmd) on 127.0.0.1"
                % (ctld_port, slurmd_port))
            problem = self.start_slurm()
            if not problem:
                return
            in_use = any("Address already in use" in tail(p, 10000)
                         for d in self.daemons for p in (d.output, d.log) if p)
            if not in_use or attempt == 3:
                raise Failure("the Slurm daemons did not start: %s (their logs are below)"
                              % problem)
            say("%s: a port was taken meanwhile; again with other ports" % problem)
            for daemon in self.daemons[1:]:
                daemon.stop()
                # Kept aside, so that the next attempt's logs hold only its own messages.
                for path in (daemon.output, daemon.log):
                    if os.path.exists(path):
                        os.replace(path, "%s.attempt%d" % (path, attempt))
            self.daemons = self.daemons[:1]

    def start_munged(self):
        key = os.path.join(self.work, "munge", "munge.key")
        # munged requires a key only its user can read; 1024 random bytes, as mungekey makes.
        fd = os.open(key, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o400)
        with os.fdopen(fd, "wb") as f:
            f.write(os.urandom(1024))
        # A Unix socket's path is limited to 107 bytes: a deep --work gets a short folder in
        # /tmp for it.
        self.munge_socket = os.path.join(self.work, "munge", "munge.socket")
        if len(self.munge_socket) > 100:
            self.socket_dir = tempfile.mkdtemp(prefix="check_cluster_munge_")
            self.munge_socket = os.path.join(self.socket_dir, "munge.socket")
        log = os.path.join(self.work, "log", "munged.log")
        # --force: munged refuses a socket, key or log under a folder that others cannot enter
        # (a build tree in /root, say) or may write; --force makes those warnings. Only root
        # uses this munged.
        daemon = Daemon("munged", [
            "munged", "--foreground", "--force", "--socket=" + self.munge_socket,
            "--key-file=" + key, "--log-file=" + log,
            "--pid-file=" + os.path.join(self.work, "run", "munged.pid"),
            "--seed-file=" + os.path.join(self.work, "munge", "munged.seed")],
            self.env, self.work, os.path.join(self.work, "log", "munged.out"), log)
        self.daemons.append(daemon)
        deadline = time.monotonic() + 20
        while not os.path.exists(self.munge_socket):
            expect(daemon.alive(), "munged exited with status %s" % daemon.proc.returncode)
            expect(time.monotonic() < deadline, "munged made no socket within 20 s")
            time.sleep(0.1)
        # A credential encoded and decoded through our socket: munge works before Slurm uses it.
        cred = run(["munge", "-n", "-S", self.munge_socket], timeout=20)
        expect(cred.returncode == 0, "munge -n failed: %s" % cred.stderr)
        decoded = run(["unmunge", "-S", self.munge_socket], timeout=20, input=cred.stdout)
        expect(decoded.returncode == 0, "unmunge failed: %s%s" % (decoded.stdout,
                                                                  decoded.stderr))
        say("munged runs (pid %d), socket %s; a credential round trip works"
            % (daemon.proc.pid, self.munge_socket))

    def start_slurm(self):
        log = lambda name: os.path.join(self.work, "log", name)  # noqa: E731
        ctld = Daemon("slurmctld", ["slurmctld", "-D", "-f", self.conf], self.env, self.work,
                      log("slurmctld.out"), log("slurmctld.log"))
        self.daemons.append(ctld)
        # -N: the node is "localhost" whatever this machine's hostname is.
        slurmd = Daemon("slurmd", ["slurmd", "-D", "-N", "localhost", "-f", self.conf],
                        self.env, self.work, log("slurmd.out"), log("slurmd.log"))
        self.daemons.append(slurmd)
        # Bounded: the node must be idle (registered, responding) within 60 s.
        deadline = time.monotonic() + 60
        state = ""
        while time.monotonic() < deadline:
            for daemon in (ctld, slurmd):
                if not daemon.alive():
                    return "%s exited with status %s" % (daemon.name, daemon.proc.returncode)
            r = run(["sinfo", "-h", "-N", "-o", "%N %T"], timeout=30, env=self.env)
            state = (r.stdout + r.stderr).strip()
            if r.returncode == 0 and state == "localhost idle":
                say("slurmctld (pid %d) and slurmd (pid %d) run; sinfo: %s"
                    % (ctld.proc.pid, slurmd.proc.pid, state))
                return None
            time.sleep(0.5)
        return "the node was not idle within 60 s; sinfo last said: %s" % state

    def stop(self):
        # slurmd first (it ends its jobs' steps), the controller next, munged last.
        for daemon in reversed(self.daemons):
            if daemon.alive():
                daemon.stop()
        if self.socket_dir:
            shutil.rmtree(self.socket_dir, ignore_errors=True)


def jobs(cluster, job_id):
    """scontrol's records of a job (one per array task once they are split)."""
    r = run(["scontrol", "-o", "show", "job", job_id], timeout=30, env=cluster.env)
    expect(r.returncode == 0, "scontrol show job %s: %s" % (job_id, r.stderr.strip()))
    records = []
    for line in r.stdout.splitlines():
        fields = dict(re.findall(r"(?:^|\s)(\w+)=(\S*)", line))
        if "JobId" in fields:
            records.append(fields)
    return records


def describe(records):
    return ", ".join("%s%s %s%s" % (
        r.get("ArrayJobId", r["JobId"]), "_" + r["ArrayTaskId"] if "ArrayTaskId" in r else "",
        r.get("JobState"), "" if r.get("Reason") in (None, "None") else " (%s)" % r["Reason"])
        for r in records)


def wait_for(cluster, array_job, merge_job, tasks, limit=300, failing=False):
    """Polls until every record of both jobs (of the array alone if merge_job is None) has
    ended, for at most limit seconds; returns (array task records, merge records). A failed
    task ends the wait at once unless failing (a failure is what the caller expects)."""
    deadline = time.monotonic() + limit
    last = None
    while True:
        for daemon in cluster.daemons:
            expect(daemon.alive(), "%s exited while the jobs ran (status %s)" % (
                daemon.name, daemon.proc.returncode))
        array = jobs(cluster, array_job)
        merge = jobs(cluster, merge_job) if merge_job else []
        now = describe(array + merge)
        if now != last:
            say("jobs: " + now)
            last = now
        failed = [r for r in array if r.get("JobState") in TERMINAL - {"COMPLETED"}]
        expect(failing or not failed, "array task(s) did not complete: " + describe(failed))
        expect(failing or not merge or merge[0].get("Reason") != "DependencyNeverSatisfied",
               "the merge can never run: " + describe(merge))
        # Done once the array is split into its tasks and every job has ended. (A pending
        # array, or its pending rest, is one record with a range of task ids.)
        if len(array) == len(tasks) and all(r.get("JobState") in TERMINAL
                                            for r in array + merge):
            ids = sorted(int(r["ArrayTaskId"]) for r in array)
            expect(ids == sorted(tasks), "array tasks %s, not %s" % (ids, sorted(tasks)))
            return array, merge
        expect(time.monotonic() < deadline, "the jobs did not end within %d s: %s" % (
            limit, now))
        time.sleep(0.5)


def slurm_time(text):
    return time.mktime(time.strptime(text, "%Y-%m-%dT%H:%M:%S"))


def expect_completed(array, merge):
    for record in array + merge:
        expect(record.get("JobState") == "COMPLETED" and record.get("ExitCode") == "0:0",
               "job %s: %s, exit code %s" % (record["JobId"], record.get("JobState"),
                                             record.get("ExitCode")))
    last_end = max(slurm_time(r["EndTime"]) for r in array)
    expect(slurm_time(merge[0]["StartTime"]) >= last_end,
           "the merge started at %s, before the last shard ended at %s" % (
               merge[0]["StartTime"], max(r["EndTime"] for r in array)))


def sbatch(cluster, folder, args, **env):
    """sbatch ARGS in folder, with env added to the environment it passes to the job."""
    r = run(["sbatch", "--parsable", *args], timeout=60, cwd=folder, env=dict(cluster.env, **env))
    expect(r.returncode == 0 and re.match(r"^\d+", r.stdout),
           "sbatch %s failed (%d): %s%s" % (" ".join(args), r.returncode, r.stdout, r.stderr))
    return re.match(r"^\d+", r.stdout).group(0)


def journals(out, shards):
    return {i: open(os.path.join(out, "shard-%d" % i, "journal.jsonl"), "rb").read()
            for i in shards}


def cut_journal(out, shard):
    """A shard killed mid-way: its journal keeps the header and half of its records."""
    journal = os.path.join(out, "shard-%d" % shard, "journal.jsonl")
    lines = open(journal, "rb").read().splitlines(keepends=True)
    kept = 1 + (len(lines) - 1) // 2
    with open(journal, "wb") as f:
        f.writelines(lines[:kept])
    say("shard-%d's journal cut to %d of its %d runs" % (shard, kept - 1, len(lines) - 1))
    return len(lines) - 1


def check_slurm(opts):
    missing = [t for t in SLURM_TOOLS if not shutil.which(t)]
    expect(not missing, "not installed: %s (Debian: apt-get install slurm-wlm munge)" % (
        ", ".join(missing)))
    expect(os.geteuid() == 0, "the slurm check starts slurmd, which must run as root "
           "(this is uid %d)" % os.geteuid())
    work = fresh_work(opts.work)
    cluster = Cluster(os.path.join(work, "cluster"))
    os.makedirs(cluster.work)
    folder = os.path.join(work, "slurm")
    os.makedirs(folder)
    out = os.path.join(folder, OUT)
    submitted = []
    try:
        t = time.monotonic()
        cluster.start()
        say("cluster up in %.1f s" % (time.monotonic() - t))

        # The sweep as README.md says: submit.sh, a 3-task array and the merge after it.
        t = time.monotonic()
        r = run([os.path.join(opts.examples, "submit.sh"), "--shards", str(SHARDS),
                 "--cpus", "1", "--vehicles", opts.vehicles, opts.experiment, OUT],
                timeout=60, cwd=folder, env=cluster.env)
        ids = dict(re.findall(r"^(sweep_job|merge_job)=(\d+)$", r.stdout, re.M))
        submitted += list(ids.values())
        expect(r.returncode == 0 and len(ids) == 2, "submit.sh failed (%d):\n%s%s" % (
            r.returncode, r.stdout, r.stderr))
        say("submit.sh: array job %s (%d tasks), merge job %s (afterok)" % (
            ids["sweep_job"], SHARDS, ids["merge_job"]))
        array, merge = wait_for(cluster, ids["sweep_job"], ids["merge_job"], range(SHARDS))
        say("jobs ended %.1f s after submission" % (time.monotonic() - t))
        expect_completed(array, merge)
        for task in range(SHARDS):
            log = os.path.join(out, "logs", "sweep-%s_%d.out" % (ids["sweep_job"], task))
            expect(os.path.exists(log), "no job output %s" % log)
            text = open(log).read()
            expect("shard %d/%d" % (task, SHARDS) in text, "%s says:\n%s" % (log, text))
        say("each of the %d tasks ran its shard; the merge started after the last one ended"
            % SHARDS)

        reference = one_machine(opts, work)
        runs = compare(reference, out)
        check_shards(out, runs)

        # One shard lost mid-way and resubmitted alone, as README.md says. Alone, the array's
        # task count (1) is not the shard count: sweep.sbatch must refuse rather than run
        # shard 0/1 (the whole sweep) ...
        t = time.monotonic()
        total = cut_journal(out, 1)
        others = journals(out, [0, 2])
        script = lambda name: os.path.join(opts.examples, name)  # noqa: E731
        shard_args = [opts.experiment, OUT, opts.vehicles]
        refused = sbatch(cluster, folder, ["--array=1", "--output=%s/logs/refused-%%A_%%a.out"
                                           % OUT, script("sweep.sbatch"), *shard_args])
        submitted.append(refused)
        # ... and, told the shard count, continue the journal (after the refused one: never two
        # tasks on one shard folder).
        again = sbatch(cluster, folder, ["--array=1", "--dependency=afterany:" + refused,
                                         "--output=%s/logs/resume-%%A_%%a.out" % OUT,
                                         script("sweep.sbatch"), *shard_args],
                       VEHICLES_SHARDS=str(SHARDS))
        submitted.append(again)
        merge_again = sbatch(cluster, folder, [
            "--dependency=afterok:" + again, "--kill-on-invalid-dep=yes",
            "--output=%s/logs/merge-%%j.out" % OUT, script("merge.sbatch"), *shard_args])
        submitted.append(merge_again)
        say("resubmitted shard 1: job %s without VEHICLES_SHARDS, job %s with it, merge %s"
            % (refused, again, merge_again))
        wait_for(cluster, refused, None, [1], failing=True)
        log = os.path.join(out, "logs", "refused-%s_1.out" % refused)
        text = open(log).read() if os.path.exists(log) else "(no %s)" % log
        expect(jobs(cluster, refused)[0].get("JobState") == "FAILED"
               and "set VEHICLES_SHARDS" in text,
               "a lone task without VEHICLES_SHARDS was not refused:\n" + text)
        array, merge = wait_for(cluster, again, merge_again, [1])
        expect_completed(array, merge)
        text = open(os.path.join(out, "logs", "resume-%s_1.out" % again)).read()
        expect("shard 1/%d: %d runs recorded" % (SHARDS, total) in text,
               "the resubmitted shard 1 says:\n" + text)
        expect(journals(out, [0, 2]) == others, "the resubmission rewrote shards 0 or 2")
        say("the lone task was refused without VEHICLES_SHARDS and completed the shard with it"
            ", %.1f s" % (time.monotonic() - t))
        compare(reference, out)
        check_shards(out, runs)
    except BaseException as e:
        print("FAIL: %s\n(the daemons' and jobs' logs follow)" % e, flush=True)
        print("\n=== the daemons' logs ===", flush=True)
        print(cluster.logs(), flush=True)
        if submitted:
            r = subprocess.run(["scontrol", "show", "job"], capture_output=True, text=True,
                               timeout=30, env=cluster.env)
            print("=== scontrol show job ===\n%s%s" % (r.stdout, r.stderr), flush=True)
        logs = os.path.join(out, "logs")
        for name in sorted(os.listdir(logs)) if os.path.isdir(logs) else []:
            print("=== job output %s ===\n%s" % (name, tail(os.path.join(logs, name))))
        raise
    finally:
        if submitted:
            # Jobs still queued or running on failure: cancelled before the daemons stop.
            subprocess.run(["scancel", *submitted], capture_output=True, timeout=30,
                           env=cluster.env)
        cluster.stop()
        say("daemons stopped")


# --- parallel ----------------------------------------------------------------------------------

def run_parallel_sh(opts, folder):
    t = time.monotonic()
    args = [os.path.join(opts.examples, "parallel.sh"), "--shards", str(SHARDS), "--jobs", "2",
            "--vehicles", opts.vehicles, opts.experiment, OUT]
    proc = subprocess.Popen(args, cwd=folder, env=clean_env(), stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=300)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        stdout, stderr = proc.communicate()
        raise Failure("parallel.sh did not finish within 300 s:\n%s%s" % (stdout[-3000:],
                                                                           stderr))
    expect(proc.returncode == 0, "parallel.sh failed (%d):\n%s\n%s" % (
        proc.returncode, stdout[-3000:], stderr))
    joblog = os.path.join(folder, OUT, "logs", "parallel.joblog")
    rows = [line.split("\t") for line in open(joblog).read().splitlines()[1:]]
    shards = sorted(re.search(r"--shard (\d+)/", row[-1]).group(1) for row in rows)
    expect(shards == [str(i) for i in range(SHARDS)] and all(row[6] == "0" for row in rows),
           "parallel.joblog:\n" + open(joblog).read())
    say("parallel.sh: %d shards and the merge in %.1f s" % (SHARDS, time.monotonic() - t))
    return stdout


def check_parallel(opts):
    expect(shutil.which("parallel"), "GNU parallel is not installed (Debian: apt-get install "
           "parallel)")
    r = run(["parallel", "--version"], timeout=30)
    expect(r.returncode == 0 and "GNU parallel" in r.stdout,
           "`parallel` is not GNU parallel (moreutils has one too): %s" % r.stdout[:200])
    work = fresh_work(opts.work)
    folder = os.path.join(work, "parallel")
    os.makedirs(folder)
    out = os.path.join(folder, OUT)
    try:
        run_parallel_sh(opts, folder)
        reference = one_machine(opts, work)
        runs = compare(reference, out)
        check_shards(out, runs)

        # A shard killed mid-way; the same command again must finish that shard alone and
        # merge the same bytes.
        total = cut_journal(out, 1)
        others = journals(out, [0, 2])
        stdout = run_parallel_sh(opts, folder)
        expect("shard 1/%d: %d runs recorded" % (SHARDS, total) in stdout,
               "the second run did not complete shard 1:\n" + stdout[-3000:])
        expect(journals(out, [0, 2]) == others, "the second run rewrote shards 0 or 2")
        compare(reference, out)
        check_shards(out, runs)
    finally:
        strays = end_strays()
        for pid, command in strays:
            say("ended stray process %d: %s" % (pid, command))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("check", choices=["slurm", "parallel"])
    parser.add_argument("--vehicles", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--work", required=True)
    opts = parser.parse_args()
    opts.vehicles = os.path.abspath(opts.vehicles)
    opts.source = os.path.abspath(opts.source)
    opts.experiment = os.path.join(opts.source, EXPERIMENT)
    opts.examples = os.path.join(opts.source, "examples", "cluster")

    # Signals from ctest (timeout) or a terminal end the check through its cleanup.
    def interrupted(sig, _):
        raise Failure("interrupted by %s" % signal.Signals(sig).name)
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(sig, interrupted)

    # Every wait below is bounded; this bounds their sum too, below ctest's TIMEOUT of 600 s,
    # so that the daemons are still stopped by this process rather than left to a SIGKILL.
    def overdue(*_):
        raise Failure("the check took more than %d s" % LIMIT_S)
    signal.signal(signal.SIGALRM, overdue)
    signal.alarm(LIMIT_S)

    subreaper = become_subreaper()
    status = 0
    try:
        expect(os.access(opts.vehicles, os.X_OK), "no vehicles binary %s" % opts.vehicles)
        expect(os.path.isfile(opts.experiment), "no experiment %s" % opts.experiment)
        for script in ("sweep.sbatch", "merge.sbatch", "submit.sh", "parallel.sh"):
            path = os.path.join(opts.examples, script)
            expect(os.access(path, os.X_OK), "%s is missing or not executable" % path)
        say("%s check of %s; work in %s%s" % (opts.check, opts.vehicles, opts.work,
                                             "" if subreaper else " (no subreaper)"))
        {"slurm": check_slurm, "parallel": check_parallel}[opts.check](opts)
    except Failure as e:
        print("FAIL: %s" % e, flush=True)
        status = 1
    finally:
        signal.alarm(0)
        for pid, command in end_strays():
            say("ended stray process %d: %s" % (pid, command))
    if status == 0:
        say("total %.1f s" % (time.monotonic() - START))
        print("ok: %s" % opts.check, flush=True)
    sys.exit(status)


if __name__ == "__main__":
    main()
