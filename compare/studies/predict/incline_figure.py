"""The friction law measured on the incline: h_stop(theta), the flow rule and the velocity profiles.

Reads the saved fit (``python -m grains hstop --out``) and the stored runs' mean steady profiles
(:mod:`grains.incline.store`); computes nothing.
"""
from __future__ import annotations


def draw(fit: dict, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from grains.incline.hstart import h_start_law
    from grains.incline.hstop import h_stop_law
    from grains.incline.store import finished_inclines, load_arrays

    fig, axes = plt.subplots(1, 3, figsize=(13, 5.2))
    ax = axes[0]
    for k, (bed, f) in enumerate(fit["beds"].items()):
        if not f:
            continue
        c = f"C{k}"
        ax.plot([p["theta"] for p in f["points"]], [p["h_stop"] for p in f["points"]], "o",
                color=c, label=f"{bed}: uniform deposit (h_stop)")
        if f.get("tilted"):
            ax.plot([t["theta"] for t in f["tilted"]], [t["h_window"] for t in f["tilted"]], "s",
                    color=c, mfc="none", alpha=0.6, label=f"{bed}: tilted deposit (not fitted)")
        if f["lower_bounds"]:
            ax.plot([b["theta"] for b in f["lower_bounds"]],
                    [b["h_stop_at_least"] for b in f["lower_bounds"]], "^", color=c, mfc="w",
                    label=f"{bed}: no flow (h_stop >=)")
        if f["upper_bounds"]:
            ax.plot([b["theta"] for b in f["upper_bounds"]],
                    [b["h_stop_below"] for b in f["upper_bounds"]], "v", color=c, mfc="w",
                    label=f"{bed}: still creeping (h_stop <)")
        if f["drained"]:
            ax.plot([d["theta"] for d in f["drained"]], [0.0] * len(f["drained"]), "x", color=c,
                    label=f"{bed}: drained (nothing left)")
        if f.get("law"):
            lw = f["law"]
            th = np.linspace(lw["theta1"] + 0.2, lw["theta2"], 200)
            ax.plot(th, h_stop_law(th, lw["theta1"], lw["theta2"], lw["L"]), "-", color=c,
                    label=f"fit: theta1 {lw['theta1']:.1f}, theta2 {lw['theta2']:.1f}, "
                          f"L {lw['L']:.2f}")
        st = f.get("start")
        if st and st["points"]:
            ax.plot([p["theta_start"] for p in st["points"]], [p["h"] for p in st["points"]],
                    ">", color=c, mfc="none",
                    label=f"{bed}: layer at rest starts (tilted {st['tilt_rate']:g} deg/t)")
            if st.get("shift"):
                t3 = st["shift"]["theta3"]
                th = np.linspace(t3 + 0.2, 35.0, 200)
                ax.plot(th, h_start_law(th, t3, st["shift"]["law"]), "--", color=c,
                        label=f"h_start: theta3 {t3:.1f} (stop law shifted)")
    ax.set_ylim(0, 34)
    ax.set_xlabel("theta [deg]")
    ax.set_ylabel("h_stop, h_start [d]")
    # below the panel: inside it the legend would hide the thick layers' start points
    ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    ax = axes[1]
    for k, (bed, f) in enumerate(fit["beds"].items()):
        if not f or not f.get("flow_rule") or not f["steady_flows"]:
            continue
        x = np.array([s["h_over_h_stop"] for s in f["steady_flows"]])
        fr = np.array([s["froude"] for s in f["steady_flows"]])
        ax.scatter(x, fr, c=[s["theta"] for s in f["steady_flows"]], cmap="viridis", s=18,
                   label=f"{bed}: steady flows (colour: theta)")
        xs = np.linspace(0, max(x.max(), 1) * 1.05, 50)
        r = f["flow_rule"]
        ax.plot(xs, r["beta"] * xs - r["gamma"], "-", color=f"C{k}",
                label=f"Fr = {r['beta']:.3f} h/h_stop - {r['gamma']:.3f}")
    ax.set_xlabel("h / h_stop(theta)")
    ax.set_ylabel("Fr = u / sqrt(g h cos theta)")
    ax.legend(fontsize=6)
    ax = axes[2]
    steady = {(s["theta"], s["seed"], s["thickness"])
              for f in fit["beds"].values() if f for s in f["steady_flows"]}
    for d in fit["dirs"]:
        for side, meta in finished_inclines(d):
            if meta["params"].get("protocol", "stop") != "stop":
                continue
            key = (float(meta["theta"]), int(meta["seed"]), float(meta["thickness"]))
            if key not in steady or meta["bed"] != "rough":
                continue
            prof = load_arrays(side)["steady_profile"].astype(float)
            y = np.arange(len(prof)) + 0.5
            ok = np.isfinite(prof)
            u = meta["steady_u"]
            ax.plot(prof[ok] / u, y[ok] / meta["steady_h"], "-", lw=0.8,
                    label=f"{key[0]:g} deg, H {key[2]:g}" if key[1] == 0 else None)
    ax.set_xlabel("u(y) / u")
    ax.set_ylabel("y / h")
    ax.set_title("steady profiles (rough bed)")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
