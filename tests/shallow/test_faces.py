"""shallow.riemann.faces: the vectorised face loop equals the pure solver, face by face.

The kernel splits the interior faces into blocks (wet, dry, mixed) and runs a
branch-free formula in each, then redoes the irregular faces with the full
solver. Whatever the pattern of dry cells, every face must carry exactly --
bit for bit -- the flux the registered pure solver gives for its two cells,
with the holding rule on top.
"""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shallow.compiled import entry
from shallow.riemann import SOLVERS
from shallow.riemann import faces as faces_module
from shallow.riemann import states as states_module
from shallow.riemann.faces import FaceArrays, FaceRule

# compiled-only helpers, called from Python through their entries (shallow.compiled)
cell_state = entry(states_module.cell_state)
dry_extent = entry(faces_module.dry_extent)
face_flux = entry(faces_module.face_flux)
fluxes = entry(faces_module.fluxes)

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
GK = 2.0
H_DRY = 2e-7


@st.composite
def states(draw):
    """Cell states with a dry pattern: none, blocks at either end or inside, or scattered."""
    n = draw(st.integers(3, 80))
    pattern = draw(st.sampled_from(["wet", "right", "left", "both ends", "inside", "scattered",
                                    "all dry"]))
    h = np.array(draw(st.lists(st.floats(1e-3, 3.0), min_size=n, max_size=n)))
    hu = np.array(draw(st.lists(st.floats(-3.0, 3.0), min_size=n, max_size=n)))
    dry = np.zeros(n, dtype=bool)
    a, b = sorted(draw(st.lists(st.integers(0, n), min_size=2, max_size=2)))
    if pattern == "right":
        dry[a:] = True
    elif pattern == "left":
        dry[:a] = True
    elif pattern == "both ends":
        dry[:a] = True
        dry[b:] = True
    elif pattern == "inside":
        dry[a:b] = True
    elif pattern == "scattered":
        dry = np.array(draw(st.lists(st.booleans(), min_size=n, max_size=n)))
    elif pattern == "all dry":
        dry[:] = True
    depth = draw(st.sampled_from([0.0, 1e-7, H_DRY]))       # dry: empty, prelayer, at tolerance
    h[dry] = depth
    hu[dry] = 0.0
    at_rest = np.array(draw(st.lists(st.booleans(), min_size=n, max_size=n)))
    hu[at_rest] = 0.0                                       # resting cells, so faces can be held
    return h, hu


def _cell_states(h, hu):
    s = np.sqrt(GK)
    u = np.empty_like(h)
    sq = np.empty_like(h)
    for i in range(h.size):
        u[i], sq[i], _ = cell_state(h[i], hu[i], H_DRY, s)
    return u, sq


@pytest.mark.parametrize("solver", sorted(SOLVERS))
@SETTINGS
@given(case=states(), hold_slope=st.sampled_from([-1.0, 0.0, 0.05, 10.0]))
def test_every_interior_face_carries_the_pure_solver_flux(solver, case, hold_slope):
    h, hu = case
    n = h.size
    u, sq = _cell_states(h, hu)
    sid = SOLVERS[solver].id
    inv_face_width = np.linspace(1.0, 2.0, n + 1)
    Fh, Fhu, ratio = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
    held, irregular = np.empty(n + 1, dtype=bool), np.empty(n + 1, dtype=bool)
    _, fallbacks = fluxes((h, hu, u, sq), inv_face_width,
                          FaceRule(sid, GK, np.sqrt(GK), H_DRY, hold_slope, False, False),
                          FaceArrays(Fh, Fhu, held, ratio, irregular))
    s = np.sqrt(GK)
    expected_fallbacks = 0
    for j in range(1, n):
        L, R = j - 1, j
        f_h, f_hu, smax, fb = face_flux(sid, (h[L], hu[L], u[L], sq[L], s * sq[L]),
                                        (h[R], hu[R], u[R], sq[R], s * sq[R]), GK, H_DRY)
        hold = hu[L] == 0.0 and hu[R] == 0.0 and abs(h[R] - h[L]) <= hold_slope
        assert held[j] == hold
        assert Fh[j] == (0.0 if hold else f_h) or (np.isnan(Fh[j]) and np.isnan(f_h))
        assert Fhu[j] == f_hu or (np.isnan(Fhu[j]) and np.isnan(f_hu))
        assert ratio[j] == smax * inv_face_width[j]
        expected_fallbacks += fb
    # the two wall faces add their own fallbacks, if any
    assert fallbacks >= expected_fallbacks


@SETTINGS
@given(case=states())
def test_dry_extent_is_the_span_and_count_of_dry_faces(case):
    h, _ = case
    n = h.size
    dry = [(h[j - 1] <= H_DRY) or (h[j] <= H_DRY) for j in range(1, n)]
    marked = [j for j, d in zip(range(1, n), dry) if d]
    first, last, count = dry_extent(h, h, H_DRY)
    assert count == len(marked)
    assert (first, last) == ((marked[0], marked[-1]) if marked else (n, 0))
