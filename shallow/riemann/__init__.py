"""Registry of Riemann solvers.

Each solver is a pure numba function of the left and right states (and the
physical parameters) returning the numerical flux and the largest wave
speed. The kernel dispatches on the integer ``id`` so that compiled code
can be cached on disk.
"""
from dataclasses import dataclass

from .hlle import hlle_flux, hlle_flux_cells
from .roe import roe_flux, roe_flux_cells


@dataclass(frozen=True)
class SolverInfo:
    name: str
    id: int
    description: str


SOLVERS = {
    "roe": SolverInfo("roe", 0, "Roe with the Harten-Hyman entropy fix; HLLE where Roe's middle depth is not positive"),
    "roe-nofix": SolverInfo("roe-nofix", 1, "Roe without entropy fix (keeps expansion shocks; for verification only)"),
    "hlle": SolverInfo("hlle", 2, "HLLE with Einfeldt speeds (positive, more diffusive)"),
}

__all__ = ["SOLVERS", "SolverInfo", "roe_flux", "hlle_flux", "roe_flux_cells", "hlle_flux_cells"]
