"""The stage cache: a hit only for the same inputs and the same code, recomputed otherwise."""
import os

import numpy as np
import pandas as pd
import pytest

from compare.accuracy import ACCURATE, Setting
from compare.report.stagecache import (StageCache, file_digest, fingerprint, source_digest,
                                             source_files, stage_key, tree_digest)
from shallow.storage import save_npz


def _package(root):
    """A tiny package: ``pkg.stage`` imports ``pkg.helper`` inside a function; ``pkg.other`` unused."""
    pkg = root / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "stage.py").write_text("def run():\n    from .helper import f\n    return f()\n")
    (pkg / "helper.py").write_text("def f():\n    return 1\n")
    (pkg / "other.py").write_text("X = 1\n")
    return pkg


class Stage:
    """A stage writing a CSV and an npz from its inputs; counts its runs; ``fail`` makes it raise."""

    def __init__(self, out):
        self.out, self.calls, self.fail = str(out), 0, False

    def __call__(self, table, n_boot):
        if self.fail:
            raise AssertionError("the stage ran although its result was cached")
        self.calls += 1
        table.assign(boot=n_boot).to_csv(os.path.join(self.out, "t.csv"), index=False)
        save_npz(os.path.join(self.out, "a.npz"), {"x": table["v"].to_numpy() * n_boot},
                 {"n_boot": n_boot}, "test")
        return {"sum": float(table["v"].sum() * n_boot), "pair": (1, 2)}


@pytest.fixture
def setup(tmp_path):
    root = tmp_path / "src"
    root.mkdir()
    _package(root)
    out = tmp_path / "out"
    out.mkdir()
    cache = StageCache(str(tmp_path / "cache"), root=str(root), packages=("pkg",))
    return cache, out, Stage(out), root


def _run(cache, out, stage, table, n_boot=20, extra=None):
    inputs = {"table": table, "n_boot": n_boot, "setting": ACCURATE, "extra": extra}
    return cache.run("s", str(out), inputs, ["pkg.stage"], lambda: stage(table, n_boot))


TABLE = pd.DataFrame({"a": [7.7, 9.1], "v": [12.5, 14.25], "path": ["x.npz", "y.npz"]})


def test_same_inputs_are_restored_not_recomputed(setup):
    cache, out, stage, _ = setup
    first = _run(cache, out, stage, TABLE.copy())
    saved = {n: (out / n).read_bytes() for n in ("t.csv", "a.npz")}
    for n in saved:
        (out / n).unlink()
    stage.fail = True
    again = _run(cache, out, stage, TABLE.copy())
    assert again == first == {"sum": 26.75 * 20, "pair": [1, 2]}
    assert {n: (out / n).read_bytes() for n in saved} == saved     # the files, byte for byte
    assert cache.hits == ["s"] and cache.misses == ["s"] and stage.calls == 1


@pytest.mark.parametrize("change", [
    lambda t, k: (t.assign(v=t["v"] + np.array([0.0, 1e-12])), k),   # one value, in the 13th digit
    lambda t, k: (t.assign(path=["x.npz", "z.npz"]), k),               # another grain file
    lambda t, k: (t.iloc[:1], k),                                       # a run fewer
    lambda t, k: (t, dict(k, n_boot=21)),                               # bootstrap resamples
    lambda t, k: (t, dict(k, extra={"seed": 1})),                       # a seed
    lambda t, k: (t, dict(k, extra=Setting("a", ACCURATE.numerics, cells=3202))),
])
def test_a_changed_input_is_recomputed(setup, change):
    cache, out, stage, _ = setup
    _run(cache, out, stage, TABLE.copy(), extra={"seed": 0})
    table, kw = change(TABLE.copy(), {"n_boot": 20, "extra": {"seed": 0}})
    _run(cache, out, stage, table, **kw)
    assert stage.calls == 2 and cache.hits == []


def test_an_edit_of_imported_code_is_recomputed_an_unrelated_one_is_not(setup):
    cache, out, stage, root = setup
    _run(cache, out, stage, TABLE)
    (root / "pkg" / "other.py").write_text("X = 2\n")             # not imported by the stage
    _run(cache, out, stage, TABLE)
    assert stage.calls == 1
    (root / "pkg" / "helper.py").write_text("def f():\n    return 2\n")   # imported in a function
    _run(cache, out, stage, TABLE)
    assert stage.calls == 2


def test_a_damaged_entry_is_recomputed(setup):
    cache, out, stage, _ = setup
    _run(cache, out, stage, TABLE)
    (entry,) = [e for e in os.listdir(cache.dir) if not e.startswith(".")]
    with open(os.path.join(cache.dir, entry, "t.csv"), "ab") as fh:
        fh.write(b"1,2,3\n")
    _run(cache, out, stage, TABLE)
    assert stage.calls == 2
    assert pd.read_csv(out / "t.csv").shape == (2, 4)             # the recomputed file, not the damaged one


def test_a_file_is_fingerprinted_by_its_content(tmp_path):
    p = tmp_path / "run.npz"
    save_npz(str(p), {"x": np.arange(3.0)}, {"m": 1}, "test")
    first = file_digest(p, arrays=True)
    save_npz(str(p), {"x": np.arange(3.0)}, {"m": 1}, "test")      # same arrays, new zip stamps
    assert file_digest(p, arrays=True) == first
    save_npz(str(p), {"x": np.arange(3.0) + 1e-15}, {"m": 1}, "test")
    assert file_digest(p, arrays=True) != first
    assert file_digest(tmp_path / "none") == "missing"


def test_unknown_inputs_are_refused():
    with pytest.raises(TypeError, match="no fingerprint"):
        fingerprint({"model": object()})
    assert fingerprint(0.1) != fingerprint(np.nextafter(0.1, 1.0))    # the next float
    assert fingerprint((1, 2.0)) != fingerprint((1, 2))


def test_the_report_stages_hash_the_code_they_run():
    names = {os.path.relpath(p, os.path.dirname(os.path.dirname(os.path.dirname(__file__))))
             for p in source_files(["compare.report.build"])}
    for needed in ("compare/report/build.py", "compare/studies/inertial.py",
                   "compare/studies/inertial_report.py", "compare/studies/continuum.py",
                   "compare/dynamics.py", "compare/report/animate.py", "compare/saved.py",
                   "compare/report/markdown.py", "compare/report/tables.py",
                   "grains/measure/continuum.py", "grains/snapshots.py", "shallow/loop.py",
                   "shallow/muscl.py", "shallow/riemann/roe.py", "infra/fits.py"):
        assert needed in names, needed
    assert "compare/cli.py" not in names           # not imported by the stages: no false miss


def test_source_digest_of_another_root_follows_edits(tmp_path):
    _package(tmp_path)
    first = source_digest(["pkg.stage"], str(tmp_path), ("pkg",))
    (tmp_path / "pkg" / "__init__.py").write_text("Y = 1\n")
    assert source_digest(["pkg.stage"], str(tmp_path), ("pkg",)) != first
    assert stage_key("s", {}, ["pkg.stage"], str(tmp_path), ("pkg",)) != \
        stage_key("t", {}, ["pkg.stage"], str(tmp_path), ("pkg",))


def test_a_directory_is_fingerprinted_by_every_file_under_it(tmp_path):
    (tmp_path / "w30" / "runs").mkdir(parents=True)
    (tmp_path / "w30" / "ensemble.csv").write_text("aspect,seed\n7.7,0\n")
    (tmp_path / "w30" / "runs" / "s0.npz").write_bytes(b"abc")
    first = tree_digest(tmp_path)
    (tmp_path / "w30" / "runs" / "s0.npz").write_bytes(b"abd")      # a run's bytes, deep down
    second = tree_digest(tmp_path)
    (tmp_path / "w30" / "runs" / "s1.npz").write_bytes(b"abd")      # a run more
    assert len({repr(first), repr(second), repr(tree_digest(tmp_path))}) == 3


def test_the_many_grain_limit_is_keyed_by_the_runs_it_reads(tmp_path):
    from compare.report.build import width_series_files
    d = tmp_path / "sweep_w30"
    d.mkdir()
    (d / "ensemble.csv").write_text("aspect,seed,file\n7.7,0,a_s0.npz\n")
    (d / "a_s0.npz").write_bytes(b"run")
    (d / "a_s0.json").write_bytes(b"{}")
    (d / "a_s1.npz.partial").mkdir()
    first = width_series_files(tmp_path)
    assert [p for p, _ in first] == ["sweep_w30/ensemble.csv", "sweep_w30/a_s0.npz",
                                     "sweep_w30/a_s0.json"]
    # a run still in progress rewrites its checkpoint: not read, no new key
    (d / "a_s1.npz.partial" / "checkpoint.pkl").write_bytes(b"step 1")
    assert width_series_files(tmp_path) == first
    (d / "a_s0.json").write_bytes(b'{"x": 1}')                     # a listed run's sidecar
    assert width_series_files(tmp_path) != first


def test_draw_once_draws_again_only_when_its_input_or_the_figure_changes(tmp_path):
    from compare.report.stagecache import draw_once
    source, target, drawn = tmp_path / "table.csv", tmp_path / "fig.png", []
    source.write_text("a\n1\n")

    def plot():
        drawn.append(1)
        target.write_bytes(b"png")
    mods = ("compare.experiments.figure",)
    assert draw_once(str(target), [str(source)], mods, plot) is True
    assert draw_once(str(target), [str(source)], mods, plot) is False      # same input: kept
    source.write_text("a\n2\n")
    assert draw_once(str(target), [str(source)], mods, plot) is True       # input changed
    target.unlink()
    assert draw_once(str(target), [str(source)], mods, plot) is True       # figure gone
    assert draw_once(str(target), [str(source)], ("infra.paper",),
                     plot) is True                                         # other code
    assert len(drawn) == 4
