"""Determinism (issue 7, item 5): the same scene gives bit-identical
shallow-water results across runs and across sweep worker counts."""
import numpy as np
import pandas as pd
import pytest

from shallow import Numerics
from shallow.problems import Layers, column_scene, dambreak_scene
from shallow.solver import run
from shallow.storage import load_npz
from shallow.sweep import column_points, run_sweep

SCENES = {
    "paper-planar": (column_scene(cells=1000), Numerics()),
    "axi-a50-eps0": (column_scene(aspect=50, geometry="axisymmetric", layers=Layers(eps=0.0)), Numerics()),
    "axi-dt-hlle": (column_scene(aspect=30, geometry="axisymmetric", cells=500),
                    Numerics(solver="hlle", dt=0.05)),
    "dambreak": (dambreak_scene(cells=800, t_end=1.0), Numerics()),
}


def fingerprint(r):
    return (r.h.tobytes(), r.hu.tobytes(), r.t_front.tobytes(), r.front.tobytes(),
            r.ledger.tobytes(), r.steps, r.dt_reductions, r.retakes,
            np.array([r.t, r.rest_time, r.front_stop_time, r.mass_now, r.energy_now]).tobytes(),
            tuple((t, p[0].tobytes(), p[1].tobytes()) for t, p in sorted(r.profiles.items())))


@pytest.mark.parametrize("name", sorted(SCENES))
def test_same_scene_bit_identical(name):
    scene, numerics = SCENES[name]
    times = (0.0, 0.3, 0.7)
    first = fingerprint(run(scene, numerics, times=times))
    run(column_scene(aspect=3.0, cells=100))          # something else in between
    assert fingerprint(run(scene, numerics, times=times)) == first


def test_rebuilt_scene_bit_identical():
    """An equal scene built anew (not the same object) gives the same bits."""
    a = run(column_scene(aspect=9.1, geometry="axisymmetric", cells=700))
    b = run(column_scene(aspect=9.1, geometry="axisymmetric", cells=700))
    assert fingerprint(a) == fingerprint(b)


def test_sweep_workers_1_and_2_bit_identical(tmp_path):
    points = column_points(geometries=("planar", "axisymmetric"), aspects=(2.0, 7.7, 30.0),
                           cells=(300,))
    one = run_sweep(points, Numerics(), workers=1, out=str(tmp_path / "w1.csv"), progress=False)
    two = run_sweep(points, Numerics(), workers=2, out=str(tmp_path / "w2.csv"), progress=False)
    pd.testing.assert_frame_equal(one.drop(columns="wall_s"), two.drop(columns="wall_s"),
                                  check_exact=True)
    a, _ = load_npz(str(tmp_path / "w1.csv.deposits.npz"), "shallow-deposits")
    b, _ = load_npz(str(tmp_path / "w2.csv.deposits.npz"), "shallow-deposits")
    assert a.keys() == b.keys()
    for k in a:
        assert a[k].tobytes() == b[k].tobytes(), k
