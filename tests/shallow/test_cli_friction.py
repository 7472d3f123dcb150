"""Command line of the mu(I) friction and the inclined bed (issue 15, item 4)."""
import json

import pytest

from shallow.cli import main

INERTIAL = ["--friction", "inertial", "--mu-s", "0.45", "--mu-2", "0.6", "--I0", "0.4",
            "--grain-size", "0.05"]


def summary(args, capsys):
    assert main(["run", "--json", *args]) == 0
    return json.loads(capsys.readouterr().out)


def test_mu2_equal_mus_gives_the_coulomb_runout(capsys):
    """The acceptance command of issue 15, at fewer cells (same rule at any resolution)."""
    coulomb = summary(["--scene", "column", "--aspect", "7.7", "--cells", "300", "--mu", "0.45"],
                      capsys)["runout"]
    inertial = summary(["--scene", "column", "--aspect", "7.7", "--cells", "300", "--friction",
                        "inertial", "--mu-s", "0.45", "--mu-2", "0.45", "--I0", "0.4",
                        "--grain-size", "0.05"], capsys)["runout"]
    assert abs(inertial - coulomb) <= 1e-10 * coulomb


def test_inertial_friction_shortens_the_column(capsys):
    coulomb = summary(["--cells", "300", "--mu", "0.45"], capsys)["runout"]
    inertial = summary(["--cells", "300", *INERTIAL], capsys)["runout"]
    assert inertial < coulomb


def test_dambreak_on_a_slope_runs_further_than_on_the_flat(capsys):
    base = ["--scene", "dambreak", "--cells", "400", "--t-end", "1.5", "--mu", "0.3"]
    flat = summary(base, capsys)["runout"]
    inclined = summary(base + ["--slope", "25"], capsys)["runout"]
    assert inclined > flat


BAD = [
    ["--friction", "inertial", "--mu-s", "0.5", "--mu-2", "0.4", "--I0", "0.4", "--grain-size", "0.05"],
    ["--friction", "inertial", "--mu-s", "0.45", "--mu-2", "0.6", "--I0", "0", "--grain-size", "0.05"],
    ["--friction", "inertial", "--mu-s", "0.45", "--mu-2", "0.6", "--I0", "0.4", "--grain-size", "0"],
    ["--friction", "inertial", "--mu-s", "0.45", "--mu-2", "0.6", "--I0", "0.4", "--grain-size", "1"],
    ["--friction", "inertial", "--mu-s", "0.45", "--mu-2", "0.6", "--I0", "0.4"],
    ["--friction", "inertial", "--mu", "0.4"],
    ["--friction", "viscous"],
    ["--mu-s", "0.3"],
    ["--slope", "10"],
    ["--scene", "dambreak", "--slope", "90"],
    ["--scene", "dambreak", "--slope", "-5"],
]


@pytest.mark.parametrize("args", BAD, ids=[" ".join(a) for a in BAD])
def test_bad_values_exit_2_with_one_line(args, capsys):
    with pytest.raises(SystemExit) as exc:
        raise SystemExit(main(["run", "--cells", "100", *args]))
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0] and "error" in err[0]
