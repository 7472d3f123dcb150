"""The prelayer eps is bounded against the initial layer (docs/compare.md, "The prelayer eps")."""
import pytest

from shallow import ParameterError
from shallow.cli import main
from shallow.problems.column import EPS_MAX_FRACTION, Layers, column_scene, scene_from_point


def test_eps_up_to_the_bound_is_accepted():
    column_scene(aspect=7.7, layers=Layers(h_i=0.1, eps=EPS_MAX_FRACTION * 0.1))
    column_scene(aspect=7.7, layers=Layers(h_i=0.01, eps=1e-7))  # exactly the bound, in floating point
    column_scene(aspect=7.7, layers=Layers(eps=0.0))


@pytest.mark.parametrize("kw", [dict(eps=1.0), dict(eps=1e-5), dict(h_i=0.01, eps=1e-6),
                                dict(rain=False, aspect=2.0, eps=1e-4)])
def test_eps_beyond_the_bound_is_rejected_with_the_reason(kw):
    with pytest.raises(ParameterError, match="eps") as exc:
        scene_from_point(kw)          # the flat parameters, as a sweep point gives them
    assert "initial layer" in str(exc.value) and "changes the runout" in str(exc.value)


def test_cli_rejects_a_large_eps_in_one_line(capsys):
    assert main(["run", "--scene", "column", "--aspect", "7.7", "--eps", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "eps" in err[0] and "Traceback" not in err[0]
