"""Peak resident memory of long runs with saved history: streamed or accumulated?

Each case runs in a fresh Python process, which reports its peak RSS
(VmHWM of /proc/self/status), its peak anonymous RSS (RssAnon sampled every
20 ms: heap, not file-backed pages such as memory-mapped snapshot files) and
the size of what it saved:

* shallow water, 64 000 cells (dry dam break in [0, 40], t = 1), with 0, 20
  and 80 stored profiles (``run(..., times=...)``), kept in memory or streamed
  to a history folder (``run(..., history=DIR)``), the result saved with
  ``Result.save``: streamed, peak RSS does not grow with the number of profiles;
* grains (if the ``grains`` package runs here): a column of about 8000 grains
  (a = 10, width 40 d) for ``--grain-time`` t0 of collapse, snapshots off and
  on (every 0.05 t0 and every 0.01 t0), written to a file.

Run: ``python benchmarks/memory.py [--grain-time 1.0] [--skip-grains]``
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import table  # noqa: E402

PEAK = """
import threading, time

def _status(key):
    for line in open('/proc/self/status'):
        if line.startswith(key):
            return int(line.split()[1]) / 1024.0

def peak_mb():
    return _status('VmHWM:')

ANON = [0.0]

def _sample():
    while True:
        ANON[0] = max(ANON[0], _status('RssAnon:'))
        time.sleep(0.02)

threading.Thread(target=_sample, daemon=True).start()

def peak_anon_mb():
    ANON[0] = max(ANON[0], _status('RssAnon:'))
    return ANON[0]
"""

SHALLOW = PEAK + """
import json, os, sys, numpy as np
from shallow import run
from shallow.problems import dambreak_scene
n_profiles, path, streamed = int(sys.argv[1]), sys.argv[2], sys.argv[3] == "1"
base = peak_mb()
scene = dambreak_scene(cells=64000, t_end=1.0)
times = list(np.linspace(0.0, 1.0, n_profiles + 1)[1:]) if n_profiles else []
history = path + ".history" if streamed else None
r = run(scene, times=times, history=history)
r.save(path)
size = os.path.getsize(path) + (sum(os.path.getsize(os.path.join(history, f))
                                    for f in os.listdir(history)) if history else 0)
print(json.dumps({"peak_mb": peak_mb(), "anon_mb": peak_anon_mb(), "import_mb": base,
                  "steps": r.steps, "file_mb": size / 2**20}))
"""

GRAINS = PEAK + """
import json, os, sys
from grains.params import RunParams
from grains.runner import run
max_time, snaps, interval, path = float(sys.argv[1]), sys.argv[2] == "1", float(sys.argv[3]), sys.argv[4]
base = peak_mb()
params = RunParams(aspect=10.0, width=40.0, seed=0, max_time=max_time, snapshots=snaps,
                   snapshot_interval=interval, monitor_interval=min(0.05, interval))
meta = run(params, out=path, progress=False)
size = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(os.path.dirname(path))
           for f in fs)
print(json.dumps({"peak_mb": peak_mb(), "anon_mb": peak_anon_mb(), "import_mb": base,
                  "grains": meta.get("grains"),
                  "file_mb": size / 2**20}))
"""


HEAD = ["run", "history", "peak RSS MB", "peak anon RSS MB", "RSS after imports MB",
        "peak growth MB", "saved MB"]


def child(code, *args, timeout=1800):
    p = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True,
                       text=True, timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "failed")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grain-time", type=float, default=1.0, help="collapse time [t0]")
    ap.add_argument("--skip-grains", action="store_true")
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for streamed in (0, 1):
            for n in (0, 20, 80):
                d = child(SHALLOW, n, os.path.join(tmp, f"s{n}_{streamed}.npz"), streamed)
                how = "streamed (history=DIR)" if streamed else "in memory"
                rows.append(("shallow 64000 cells", f"{n} profiles, {how}", d["peak_mb"],
                             d["anon_mb"], d["import_mb"], d["peak_mb"] - d["import_mb"],
                             d["file_mb"]))
        print(table(rows, HEAD))
        for k, how in ((0, "in memory"), (3, "streamed")):
            per = (rows[k + 2][5] - rows[k][5]) / 80
            print(f"shallow, {how}: peak RSS grows by {per:.2f} MB per stored profile (one "
                  f"profile of h and hu is {64000 * 16 / 2**20:.2f} MB)")
        shallow_rows = len(rows)
        if args.skip_grains:
            return
        grows = []
        for snaps, interval in ((0, 0.05), (1, 0.05), (1, 0.01)):
            sub = os.path.join(tmp, f"g{snaps}_{interval}")
            os.makedirs(sub)
            try:
                d = child(GRAINS, args.grain_time, snaps, interval, os.path.join(sub, "run.npz"))
            except (RuntimeError, subprocess.TimeoutExpired) as e:
                print(f"grains run failed or timed out ({e}); grain memory not measured")
                return
            label = "no snapshots" if not snaps else f"snapshots every {interval} t0"
            grows.append(d["anon_mb"])
            rows.append((f"grains {d['grains']} grains, {args.grain_time:g} t0", label,
                         d["peak_mb"], d["anon_mb"], d["import_mb"],
                         d["peak_mb"] - d["import_mb"], d["file_mb"]))
        print()
        print(table(rows[shallow_rows:], HEAD))
        print(f"grains: peak anonymous RSS with the densest snapshots minus without: "
              f"{grows[2] - grows[0]:.1f} MB, while the saved snapshots take "
              f"{rows[-1][6] - rows[shallow_rows][6]:.1f} MB (compressed)")


if __name__ == "__main__":
    main()
