"""``python -m grains incline`` (runs) and ``python -m grains hstop`` (the fitted laws).

Wired into :mod:`grains.cli` by :func:`add_parsers` and :data:`COMMANDS`.
"""

import json
import os
import sys

from ..cliargs import float_list as _floats, int_list as _ints
from .params import BEDS, PROTOCOLS, InclineParams

_DEFAULTS = InclineParams(theta=20.0)


def _beds(text):
    import argparse

    values = [v.strip() for v in text.split(",") if v.strip()]
    bad = [v for v in values if v not in BEDS]
    if bad or not values:
        raise argparse.ArgumentTypeError(f"beds must be among {','.join(BEDS)}: {text!r}")
    return values


def add_parsers(sub) -> None:
    """Add the ``incline`` and ``hstop`` sub-commands to ``python -m grains``."""
    p = sub.add_parser(
        "incline", help="layers on an inclined bed: steady flows and h_stop(theta)",
        description="Rain a layer of the collapse's grains on a bed, tilt it to theta, "
                    "recirculate it (steady flow in the middle of the chute), then drain it "
                    "(the deposit it leaves is h_stop). Every (bed, length, thickness, theta, "
                    "seed) is one run DIR/{bed}_L{length}_H{thickness}_t{theta}_s{seed}.npz "
                    "(+ .json); DIR/incline.csv lists them. Lengths in d, times in sqrt(d/g).")
    p.add_argument("--thetas", type=_floats, required=True, help="angles [deg], e.g. 18,20,22")
    p.add_argument("--seeds", type=_ints, default=[0], help="seeds, e.g. 0,1 (default 0)")
    p.add_argument("--beds", type=_beds, default=["rough"],
                   help="floor (the collapse's flat floor) and/or rough (fixed 1 d disks); "
                        "default rough")
    p.add_argument("--thicknesses", type=_floats, default=[_DEFAULTS.thickness],
                   help=f"layer thicknesses rained [d] (default {_DEFAULTS.thickness:g})")
    p.add_argument("--lengths", type=_floats, default=[_DEFAULTS.length],
                   help=f"chute lengths [d] (default {_DEFAULTS.length:g})")
    p.add_argument("--feed-time", type=float, default=_DEFAULTS.feed_time,
                   help=f"recirculating phase [sqrt(d/g)] (default {_DEFAULTS.feed_time:g})")
    p.add_argument("--drain", choices=("wall", "open"), default=_DEFAULTS.drain,
                   help="upstream end in the drain: the wall stays (default) or is removed "
                        "when the feed stops (the tail drains away, Pouliquen's protocol)")
    p.add_argument("--max-time", type=float, default=_DEFAULTS.max_time,
                   help=f"longest drain phase [sqrt(d/g)] (default {_DEFAULTS.max_time:g})")
    p.add_argument("--steady-span", type=float, default=_DEFAULTS.steady_span,
                   help=f"end of the feed over which the steady flow is measured "
                        f"[sqrt(d/g)] (default {_DEFAULTS.steady_span:g})")
    p.add_argument("--window", type=float, default=_DEFAULTS.window,
                   help=f"measuring window, fraction of the chute at its middle "
                        f"(default {_DEFAULTS.window:g})")
    p.add_argument("--protocol", choices=PROTOCOLS, default=_DEFAULTS.protocol,
                   help="stop (default): feed then drain, the steady flow and h_stop; start: "
                        "the layer at rest between both walls, tilted to each theta and its "
                        "slope raised at --tilt-rate until the window moves (h_start)")
    p.add_argument("--tilt-rate", type=float, default=None,
                   help=f"start: the slope's rise [deg per sqrt(d/g)] (default "
                        f"{_DEFAULTS.tilt_rate:g})")
    p.add_argument("--theta-max", type=float, default=None,
                   help=f"start: the largest slope [deg] (default {_DEFAULTS.theta_max:g})")
    p.add_argument("--start-displacement", type=float, default=None,
                   help=f"start: the window's displacement in one motion that is a start [d] "
                        f"(default {_DEFAULTS.start_displacement:g})")
    p.add_argument("--frame-interval", type=float, default=_DEFAULTS.frame_interval,
                   help=f"interval of stored frames [sqrt(d/g)] (default "
                        f"{_DEFAULTS.frame_interval:g}; the first and last always)")
    p.add_argument("--iterations", type=int, default=_DEFAULTS.iterations,
                   help=f"contact-solver iterations (default {_DEFAULTS.iterations}, the "
                        "reference collapses')")
    p.add_argument("--out", required=True, help="output directory DIR")
    p.add_argument("--workers", type=int, default=1, help="local processes (default 1)")
    p.add_argument("--resume", action="store_true",
                   help="keep finished runs, continue killed ones from their checkpoints")
    p.add_argument("--dask", action="store_true", help="run on a Dask cluster")
    p.add_argument("--scheduler", help="address of a Dask scheduler (implies --dask)")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")

    h = sub.add_parser(
        "hstop", help="fit h_stop(theta) and the flow rule to stored incline runs",
        description="Per bed: h_stop(theta) = L d (tan theta2 - tan theta)/(tan theta - "
                    "tan theta1) and Fr = beta h/h_stop - gamma, with bootstrap 95 %% "
                    "intervals, from the incline runs stored under DIRS; and the "
                    "chute-length check.")
    h.add_argument("dirs", nargs="*", default=None,
                   help="directories of incline runs (default: data/grains/incline*)")
    h.add_argument("--bootstrap", type=int, default=2000, help="resamples (default 2000)")
    h.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
    h.add_argument("--length", type=_floats, default=None,
                   help="chute length(s) [d] whose runs are fitted, e.g. 150 or 300,600 "
                        "(pooled; default: the length most runs have); the other lengths "
                        "enter the chute-length check")
    h.add_argument("--uniform-drop", type=float, default=None,
                   help="largest thickness drop [d] across the window of a deposit fitted as "
                        "uniform (default 0.5; the fits at 0.5, 1, 2 d and every deposit are "
                        "printed beside it)")
    h.add_argument("--out", help="also write the fit as JSON to this file")
    h.add_argument("--json", action="store_true", help="print the fit as JSON")


def cmd_incline(args) -> int:
    from .ensemble import incline_tasks, run_tasks, run_tasks_dask

    if args.workers < 1:
        raise ValueError("--workers must be at least 1")
    kw = dict(feed_time=args.feed_time, max_time=args.max_time, steady_span=args.steady_span,
              window=args.window, iterations=args.iterations, drain=args.drain,
              frame_interval=args.frame_interval, protocol=args.protocol)
    start_only = {"tilt_rate": args.tilt_rate, "theta_max": args.theta_max,
                  "start_displacement": args.start_displacement}
    given = {k: v for k, v in start_only.items() if v is not None}
    if args.protocol == "start":
        kw.update(given)
    elif given:
        raise ValueError(f"--{next(iter(given)).replace('_', '-')} is an option of "
                         "--protocol start")
    tasks = incline_tasks(args.thetas, args.seeds, args.out, beds=args.beds,
                          thicknesses=args.thicknesses, lengths=args.lengths, **kw)
    if args.dask or args.scheduler:
        rows = run_tasks_dask(tasks, args.out, scheduler=args.scheduler,
                              workers=args.workers, resume=args.resume,
                              progress=not args.no_progress)
    else:
        rows = run_tasks(tasks, args.out, workers=args.workers, resume=args.resume,
                         progress=not args.no_progress)
    if args.json:
        print(json.dumps(rows, indent=1))
    elif args.protocol == "start":
        for r in rows:
            print(f"{r['bed']:5s} L={r['length']:g} H={r['thickness']:g} from {r['theta']:g} "
                  f"at {r['tilt_rate']:g} deg/t seed={r['seed']}: {r['stopped_by']} "
                  f"theta_start={r['theta_start']} h={r['h_layer']}")
    else:
        for r in rows:
            hs = r["h_stop"] if r["h_stop"] is not None else r["h_stop_lower_bound"]
            print(f"{r['bed']:5s} L={r['length']:g} H={r['thickness']:g} theta={r['theta']:g} "
                  f"seed={r['seed']}: steady={r['steady']} Fr={r.get('froude')} "
                  f"stopped_by={r['stopped_by']} h={hs}")
    return 0


def cmd_hstop(args) -> int:
    from .hstop import default_dirs, fit_all, format_fit

    dirs = args.dirs or default_dirs()
    if not dirs:
        raise ValueError("no incline runs: give their directories")
    for d in dirs:
        if not os.path.isdir(d):
            raise ValueError(f"not a directory: {d}")
    if args.bootstrap < 10:
        raise ValueError("--bootstrap must be at least 10")
    if args.length is not None and not all(v > 0 for v in args.length):
        raise ValueError("--length must be positive")
    kw = {}
    if args.uniform_drop is not None:
        if not args.uniform_drop > 0:
            raise ValueError("--uniform-drop must be positive")
        kw["drop_max"] = args.uniform_drop
    fit = fit_all(dirs, n_boot=args.bootstrap, seed=args.seed, main_length=args.length, **kw)
    if args.out:
        from ..atomic import write_json

        write_json(args.out, fit)
    if args.json:
        print(json.dumps(fit, indent=1))
    else:
        sys.stdout.write(format_fit(fit))
    return 0


COMMANDS = {"incline": cmd_incline, "hstop": cmd_hstop}
