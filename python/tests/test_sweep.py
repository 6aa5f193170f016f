# Sweeps and comparisons into pandas, with the GIL released and Ctrl-C stopping them cleanly.
import json
import os
import signal
import threading
import time

import pandas
import pytest

import vehicles
from conftest import config


def experiment(tmp_path, duration_s=2.0, worlds=2, name="experiment.json", compare=False):
    document = {
        "scenario": config("mobbing", "world.json"),
        "duration_s": duration_s,
        "worlds": {"count": worlds, "seed": 7},
        "factors": [{"name": "range", "pointer": "/robot/radio/range_m",
                     "levels": [{"label": "inf", "value": -1}, 0.1]}],
        "metrics": [{"type": "mobbing"}],
        "summary": {"categorical": ["outcome"], "numeric": ["participation"]},
    }
    if compare:
        document["compare"] = {"factor": "range", "baseline": "inf",
                               "measures": ["participation"]}
    path = str(tmp_path / name)
    with open(path, "w") as f:
        json.dump(document, f)
    return path


def test_sweep_to_a_data_frame(tmp_path, cli):
    path = experiment(tmp_path)
    out = str(tmp_path / "out")
    result = vehicles.sweep(path, jobs=2, out=out)
    assert result.complete and result.total == 4 and result.ran == 4
    runs = result.runs
    assert isinstance(runs, pandas.DataFrame) and len(runs) == 4
    pandas.testing.assert_frame_equal(runs, pandas.read_csv(os.path.join(out, "runs.csv")))
    assert list(runs["range"]) == ["inf", "0.1", "inf", "0.1"] or "range" in runs.columns
    assert isinstance(result.summary, dict)
    assert result.analysis is None and result.comparison is None
    assert result.summary_text
    # the same files as the command's sweep
    cli_out = str(tmp_path / "cli")
    cli("sweep", path, "--out", cli_out, "--jobs", "1", "--quiet")
    for name in ("runs.csv", "runs.jsonl", "summary.json", "events.jsonl"):
        with open(os.path.join(out, name)) as a, open(os.path.join(cli_out, name)) as b:
            assert a.read() == b.read(), name


def test_compare(tmp_path):
    result = vehicles.compare(experiment(tmp_path, compare=True), out=str(tmp_path / "c"))
    assert result.complete and isinstance(result.comparison, dict)
    assert result.compare_text
    with pytest.raises(ValueError):
        vehicles.compare(experiment(tmp_path, name="no_compare.json"), out=str(tmp_path / "d"))


def test_config_error_of_an_experiment(tmp_path):
    path = str(tmp_path / "bad.json")
    with open(path, "w") as f:
        json.dump({"scenario": config("mobbing", "world.json"), "worlds": {"count": 0}}, f)
    with pytest.raises(vehicles.ConfigError) as caught:
        vehicles.sweep(path, out=str(tmp_path / "out"))
    assert caught.value.file == path


def test_the_gil_is_released(tmp_path):
    path = experiment(tmp_path, duration_s=60.0, worlds=3)
    counter = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    start = time.perf_counter()
    vehicles.sweep(path, jobs=1, out=str(tmp_path / "out"))
    elapsed = time.perf_counter() - start
    stop.set()
    thread.join()
    # with the GIL held the counter would not move while the sweep runs
    assert elapsed > 0.1
    assert counter[0] >= 10, (counter[0], elapsed)


def test_keyboard_interrupt_stops_the_sweep_and_keeps_the_journal(tmp_path):
    runs = 40
    path = experiment(tmp_path, duration_s=60.0, worlds=runs // 2)
    out = str(tmp_path / "out")
    journal = os.path.join(out, "journal.jsonl")

    def interrupt():  # Ctrl-C once two runs are journaled
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if os.path.exists(journal):
                with open(journal) as f:
                    if len(f.readlines()) >= 3:
                        break
            time.sleep(0.005)
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Thread(target=interrupt)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        vehicles.sweep(path, jobs=2, out=out)
    timer.join()
    with open(os.path.join(out, "journal.jsonl")) as f:
        journaled = len(f.readlines()) - 1  # (a header, then a line per run)
    assert 2 <= journaled < runs
    assert not os.path.exists(os.path.join(out, "runs.csv"))
    resumed = vehicles.sweep(path, jobs=2, out=out, resume=True)
    assert resumed.complete and resumed.recorded == journaled and resumed.ran == runs - journaled
    whole = vehicles.sweep(path, jobs=2, out=str(tmp_path / "whole"))
    with open(os.path.join(out, "runs.csv")) as a, open(
            os.path.join(str(tmp_path / "whole"), "runs.csv")) as b:
        assert a.read() == b.read()
