#!/usr/bin/env bash
# Optional setup for benchmarks/kernel_speed.py part (c): PyClaw's compiled Roe solver.
# Never a CI or test dependency. clawpack builds its Fortran Riemann solvers with gfortran.
set -euo pipefail
if ! command -v gfortran >/dev/null 2>&1; then
    (apt-get install -y gfortran || (apt-get update && apt-get install -y gfortran))
fi
pip install clawpack
python -c "from clawpack import riemann; from clawpack.riemann import shallow_roe_with_efix_1D; print('clawpack ok')"
