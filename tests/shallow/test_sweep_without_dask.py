"""The default sweep needs no dask: run with dask made unimportable (not skipped
when dask is missing, so it runs wherever the suite runs)."""
import subprocess
import sys

import pytest

from shallow.cli import main
from shallow.sweep import column_points, load_sweep, run_sweep

#: Entries that make ``import dask`` / ``import distributed`` raise ImportError.
NO_DASK = ("dask", "dask.distributed", "distributed")


@pytest.fixture
def no_dask(monkeypatch):
    for name in NO_DASK:
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(ImportError):
        import dask  # noqa: F401


def test_serial_sweep_runs_without_dask(no_dask, tmp_path):
    out = tmp_path / "s.csv"
    table = run_sweep(column_points(aspects=(2.0,), cells=(100,)), out=str(out), progress=False)
    assert len(table) == 1 and table["runout"].iloc[0] > 0
    assert load_sweep(str(out))[0]["runout"].iloc[0] == table["runout"].iloc[0]


def test_cli_dask_sweep_without_dask_is_one_clear_error(no_dask, tmp_path, capsys):
    code = main(["sweep", "--aspects", "2", "--cells", "100", "--dask",
                 "--out", str(tmp_path / "s.csv")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "dask" in err and "Traceback" not in err
    assert not (tmp_path / "s.csv").exists()


def test_cli_sweep_in_a_process_without_dask(tmp_path):
    """A fresh interpreter with dask blocked: nothing on the default path imports it."""
    out = tmp_path / "s.csv"
    block = "import sys; sys.modules.update(dict.fromkeys(%r)); " % (NO_DASK,)
    p = subprocess.run([sys.executable, "-c", block + "from shallow.cli import main; "
                        "raise SystemExit(main(['sweep', '--aspects', '2', '--cells', '100', "
                        f"'--out', {str(out)!r}]))"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert out.exists()
