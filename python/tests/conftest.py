"""Shared fixtures of the raylab Python tests (ctest -R Python; docs/python.md).

ctest sets PYTHONPATH to the module's folder and RAYLAB_BINARY to the `raylab` command the tests compare
against; run by hand, the command is looked up next to the module (<build>/python/raylab*.so ->
<build>/raylab).
"""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import raylab

SOURCE_DIR = pathlib.Path(os.environ.get("RAYLAB_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def cli():
    """Runs `raylab ARGS...`, returns its stdout; a non-zero exit fails the test with its stderr."""
    binary = os.environ.get("RAYLAB_BINARY") or str(pathlib.Path(raylab.__file__).resolve().parents[1] / "raylab")
    assert os.access(binary, os.X_OK), f"no raylab command at {binary} (set RAYLAB_BINARY)"

    def run(*args):
        r = subprocess.run([binary, *map(str, args)], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, f"raylab {' '.join(map(str, args))} failed ({r.returncode}): {r.stderr}"
        return r.stdout

    return run


def read_pfm(path):
    """A PFM read without raylab: rows are stored bottom row first, so the array is flipped to top first."""
    with open(path, "rb") as f:
        assert f.readline().strip() == b"PF"
        width, height = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return data.reshape(height, width, 3)[::-1].astype(np.float32)


def read_json(path):
    with open(path) as f:
        return json.load(f)
