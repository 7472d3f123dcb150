"""Shared helpers of the grains tests: tiny columns that run in about a second."""

import os
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(REPO, "data", "grains")

#: A tiny column: 10 d wide, aspect 2 (about 100 grains, under a second).
TINY = {"aspect": 2.0, "width": 10.0}


def load_benchmark(name):
    """Import ``benchmarks/NAME.py`` (not a package) as a module."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, os.path.join(REPO, "benchmarks", name + ".py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_cli(*args, timeout=300):
    """Run ``python -m grains ARGS`` in the repository; return the CompletedProcess."""
    env = dict(os.environ, PYTHONPATH=REPO)
    return subprocess.run([sys.executable, "-m", "grains", *args], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture
def tiny_params():
    from grains.params import RunParams

    return RunParams(**TINY)


@pytest.fixture(scope="module")
def stored_sweep(tmp_path_factory):
    """A data directory holding a copy of the stored reference sweep (18 small runs)."""
    import shutil

    root = tmp_path_factory.mktemp("stored") / "grains"
    shutil.copytree(os.path.join(DATA, "sweep_layers_w30"), root / "sweep_layers_w30")
    return str(root)
