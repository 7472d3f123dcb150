"""benchmarks/grains_resume_cost.py: the three restores of one checkpoint, end to end."""

import os
import signal

import pytest

from grains import parking
from grains.runner import FAULT_KILL_ENV, work_dir

from .conftest import load_benchmark
from .test_checkpoint import KILL_ARGS, _cli


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("grains_resume_cost")


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    out = tmp_path_factory.mktemp("resume") / "killed.npz"
    res = _cli(*KILL_ARGS, "--out", str(out), env={FAULT_KILL_ENV: "0.5"})
    assert res.returncode == -signal.SIGKILL, res.stderr
    return out


def test_the_pooled_restore_continues_pymunks_and_the_table_is_written(
        bench, killed, tmp_path, monkeypatch):
    monkeypatch.setattr(bench, "RESULTS", str(tmp_path))
    checkpoint = os.path.join(work_dir(killed), "checkpoint.pkl")
    res = {mode: bench.measure(bench.read_payload(checkpoint), mode, 1, 1)
           for mode in bench.MODES}
    assert len({m["n"] for m in res.values()}) == 1
    # two steps after the restore of a collapse, the pooled restore is pymunk's but for the
    # ended contacts pymunk warm-starts (grains.checkpoint._WarmStart): much nearer to it
    # than a fresh space without contact history, which is another run (0.029 against
    # 0.39 when written)
    pooled_gap = abs(res["pooled"]["state"] - res["pymunk"]["state"]).max()
    fresh_gap = abs(res["fresh"]["state"] - res["pymunk"]["state"]).max()
    assert fresh_gap > 1e-6 and pooled_gap < 0.25 * fresh_gap, (pooled_gap, fresh_gap)
    parking.park_run(killed)
    assert bench.main([parking.parked_path(killed), "--steps", "1", "--repeats", "1"]) == 0
    text = (tmp_path / "grains_resume_cost.txt").read_text()
    assert all(mode in text for mode in bench.MODES) and "x pooled" in text
    assert text.count("0 (bit for bit)") >= 1           # pymunk against itself


@pytest.mark.parametrize("args", [["/nonexistent/checkpoint.pkl"], ["CK", "--steps", "0"],
                                  ["CK", "--repeats", "-1"]])
def test_bad_input_is_one_line_and_exit_2(bench, killed, args, capsys):
    args = [os.path.join(work_dir(killed), "checkpoint.pkl") if a == "CK" else a for a in args]
    assert bench.main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "grains_resume_cost" in err
