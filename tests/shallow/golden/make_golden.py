"""Regenerate the stored sweep rows: ``python tests/shallow/golden/make_golden.py``.

Writes sweep_rows.csv and sweep_rows.json (command, commit, versions). The
regression test pairs these numbers with invariants (exact rained volume,
mass ledger, non-negative numerical dissipation) that hold independently.
"""
import json
import os
import subprocess

from shallow.result import versions
from shallow.sweep import column_points, run_sweep

HERE = os.path.dirname(os.path.abspath(__file__))
POINTS = dict(geometries=["planar", "axisymmetric"], aspects=[2.0, 7.7, 20.0], cells=[400])


def main():
    table = run_sweep(column_points(**POINTS), progress=False)
    table.to_csv(os.path.join(HERE, "sweep_rows.csv"), index=False)
    meta = {"command": "python tests/shallow/golden/make_golden.py", "points": POINTS,
            "versions": versions(),
            "dirty": bool(subprocess.run(["git", "status", "--porcelain", ":/shallow"],
                                         capture_output=True, text=True, cwd=HERE).stdout.strip())}
    with open(os.path.join(HERE, "sweep_rows.json"), "w") as f:
        json.dump(meta, f, indent=1)


if __name__ == "__main__":
    main()
