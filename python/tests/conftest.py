# Shared fixtures: the source tree (VEHICLES_SOURCE_DIR, else this file's), the `vehicles`
# command of the same build (VEHICLES_COMMAND) and a runner for it.
import os
import subprocess

import pytest

SOURCE = os.environ.get("VEHICLES_SOURCE_DIR",
                        os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
COMMAND = os.environ.get("VEHICLES_COMMAND", "vehicles")


def config(*parts):
    return os.path.join(SOURCE, "configs", *parts)


@pytest.fixture
def source():
    return SOURCE


@pytest.fixture
def cli():
    def run(*args, check=True):
        done = subprocess.run([COMMAND, *args], capture_output=True, text=True, timeout=600)
        if check and done.returncode != 0:
            raise AssertionError("vehicles %s: %s" % (" ".join(args), done.stderr))
        return done
    return run
