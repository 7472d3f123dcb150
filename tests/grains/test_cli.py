"""Command line: --help, --json fields, bad input gives one line and exit code 2."""

import json
import os

import pytest

from .conftest import run_cli

JSON_KEYS = {"runout", "final_height", "duration", "grains", "stray_grains",
             "aspect_measured", "wall_s"}


@pytest.mark.parametrize("command", [[], ["run"], ["ensemble"], ["numerics"], ["fit"],
                                     ["manifest"]])
def test_help(command):
    res = run_cli(*command, "--help")
    assert res.returncode == 0 and "usage" in res.stdout


def test_run_json(tmp_path):
    out = tmp_path / "r.npz"
    res = run_cli("run", "--aspect", "2", "--width", "10", "--out", str(out), "--json")
    assert res.returncode == 0, res.stderr
    line = json.loads(res.stdout)
    assert JSON_KEYS <= set(line)
    assert line["grains"] > 50 and "collapse" in res.stderr  # the progress bar
    assert out.exists() and out.with_suffix(".json").exists()


@pytest.mark.parametrize("args,word", [
    (["--aspect", "0"], "aspect"),
    (["--aspect", "-3"], "aspect"),
    (["--aspect", "nan"], "aspect"),
    (["--aspect", "abc"], "aspect"),
    (["--aspect", "2", "--width", "4"], "width"),
    (["--aspect", "2", "--dt", "0.2"], "dt"),
    (["--aspect", "2", "--out", "/nonexistent/dir/r.npz"], "does not exist"),
    (["--aspect", "2", "--out", "/proc/r.npz"], "not writable"),
    (["--aspect", "2", "--resume"], "resume"),
    ([], "aspect"),
])
def test_bad_input_is_one_line_exit_2(args, word, tmp_path):
    res = run_cli("run", "--no-progress", *args)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and res.stderr.startswith("error:")
    assert word in res.stderr
    assert "Traceback" not in res.stderr


def test_bad_ensemble_input(tmp_path):
    res = run_cli("ensemble", "--aspects", "2,x", "--out", str(tmp_path))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    res = run_cli("ensemble", "--aspects", "2", "--workers", "0", "--out", str(tmp_path),
                  "--no-progress")
    assert res.returncode == 2 and "workers" in res.stderr
    assert not os.path.exists(tmp_path / "ensemble.csv")


def test_fit_and_manifest_bad_input(tmp_path):
    res = run_cli("fit", str(tmp_path / "missing.csv"))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    res = run_cli("manifest", "--verify", str(tmp_path))
    assert res.returncode == 2 and "manifest" in res.stderr
