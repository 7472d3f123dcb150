"""compare: discrete grains against raining shallow water (Larrieu, Staron & Hinch 2006).

Modules
-------
``coarse``       coarse-graining a grain snapshot onto folded shallow-water bins
``grainruns``    the grain reference runs in ``data/grains`` (discovery, units, profiles)
``swdynamics``   shallow-water front histories and profiles at fractions of t_inf
``dynamics``     the comparison at one aspect ratio (figures 3, 5, 6; ``comparison.csv``)
``misfit``       relative differences and L1 distances
``calibrate``    fitting mu to the grain runouts, with a bootstrap interval
``accuracy``     the named numerical settings and the discretisation error estimates
``sweeps``       the shallow-water sweeps the report needs, on one process pool
``widths``       the box-width study
``progress``     stage lines with elapsed time and progress bars on stderr
``animate``      the film: grain snapshots with shallow water's h(x, t) over them
``laws``         our fits beside the paper's laws (``laws.csv``)
``extrafits``    runout law against mu and h_i, no-rain runout, fitted-mu law
``figures``      every figure, drawn from saved results only
``report``       the main job; ``reportmd`` writes ``report.md``
``cli``          ``python -m compare report|calibrate|figures|animate``

Units: lengths r0, times t0 = sqrt(2 r0/g) (g = 2 in shallow water), velocities
sqrt(g r0). Grain arrays (d = 1, g = 1) are converted in ``grainruns``.
"""
from .calibrate import calibrate
from .coarse import Profiles, coarse_grain
from .report import build_report

__all__ = ["coarse_grain", "Profiles", "calibrate", "build_report"]
