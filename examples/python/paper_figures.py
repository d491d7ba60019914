#!/usr/bin/env python3
"""The figures of the seed paper from Python: the passive arc-foot walker's bifurcation diagram over
slope, and its basins of attraction at slope 0.078 without control and with the shipped policy
(data/policies/arc-foot-ddpg-per.json), drawn with matplotlib.

    PYTHONPATH=build/python python3 examples/python/paper_figures.py --out figures

The defaults are the paper's resolution (about a minute on two cores); the test suite runs it small
(--slopes 12 --cells 12 --transient 40 --record 16). Writes <out>/bifurcation.png,
<out>/basins.png and prints what it drew.
"""
import argparse
import pathlib
import sys
import time

import numpy as np

import saunter

HERE = pathlib.Path(__file__).resolve().parent
POLICY = HERE.parents[1] / "data" / "policies" / "arc-foot-ddpg-per.json"
SLOPE = 0.078


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures", help="output directory")
    ap.add_argument("--slopes", type=int, default=300, help="slopes of the bifurcation diagram")
    ap.add_argument("--slope-min", type=float, default=0.005)
    ap.add_argument("--slope-max", type=float, default=0.2)
    ap.add_argument("--transient", type=int, default=200, help="steps dropped at each slope")
    ap.add_argument("--record", type=int, default=64, help="steps recorded at each slope")
    ap.add_argument("--cells", type=int, default=120, help="basin cells per axis")
    ap.add_argument("--steps", type=int, default=50, help="steps per basin cell")
    ap.add_argument("--policy", default=str(POLICY), help="policy file for the controlled basin")
    ap.add_argument("--threads", type=int, default=0, help="worker threads (0: all cores)")
    args = ap.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")  # files only: no display needed
    import matplotlib.pyplot as plt

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    saunter.tables_as = "dict"  # columns as NumPy arrays, with or without pandas

    # The bifurcation diagram: theta1 after heel strike against slope, each slope walked from the
    # previous one's final state (one chunk: a slowly steepening slope), starting on the stable gait
    # of the lowest slope; and the period doublings that continuation locates on the branches.
    t0 = time.monotonic()
    start = saunter.fixed_point("arc-foot", slope=args.slope_min).gait
    d = saunter.bifurcation("arc-foot", slope_min=args.slope_min, slope_max=args.slope_max, slopes=args.slopes,
                            transient=args.transient, record=args.record, mode="continue", chunks=1,
                            init=start.state, threads=args.threads)
    c = saunter.continuation("arc-foot", slope_min=args.slope_min, slope_max=args.slope_max)
    pts, summary = d.points, d.summary
    walked = pts["status"] == "walked"
    fig, (ax, axl) = plt.subplots(2, 1, figsize=(7, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    ax.plot(pts["slope"][walked], pts["theta1"][walked], ",", color="k")
    sp = c.special_points
    for x in sp["slope"][sp["type"] == "period_doubling"]:
        for a in (ax, axl):
            a.axvline(x, color="tab:red", lw=0.6, ls=":")
    ax.set_ylabel(r"$\theta_1$ after heel strike [rad]")
    ax.set_title("arc-foot walker, passive: final states over slope (red: period doublings)")
    axl.plot(summary["slope"], summary["lyapunov"], "-", lw=0.8)
    axl.axhline(0, color="grey", lw=0.5)
    axl.set_xlabel("slope [rad]")
    axl.set_ylabel("Lyapunov exp.")
    fig.tight_layout()
    fig.savefig(out / "bifurcation.png", dpi=150)
    plt.close(fig)
    periods = summary["period_estimate"][np.isfinite(summary["period_estimate"])]
    print(f"bifurcation: {args.slopes} slopes, {walked.sum()} recorded states, periods seen "
          f"{sorted(set(periods.astype(int).tolist()))}; period doublings at "
          f"{', '.join(f'{x:.4f}' for x in c.cascade)}; {time.monotonic() - t0:.1f} s")

    # The basins at slope 0.078 over (theta1, dtheta1) through Table 3 state a (the model's
    # plausible range), passive and with the policy, on the same grid.
    t0 = time.monotonic()
    policy = saunter.Policy(args.policy)
    common = dict(init="a", cells=args.cells, steps=args.steps, threads=args.threads)
    basins = {"passive": saunter.basin("arc-foot", controller="passive", **common),
              "policy": saunter.basin("arc-foot", controller=policy, **common)}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5), sharey=True)
    for ax, (name, b) in zip(axes, basins.items()):
        ax.imshow(b.image(), extent=b.extent, aspect="auto")  # the CLI's colours; top row = highest dtheta1
        share = b.counts["converged"] / b.counts["total"]
        ax.set_title(f"{name}: {share:.1%} of the slice converges")
        ax.set_xlabel(b.axes[0].name + " [rad]")
        for a in b.attractors:
            ax.plot(a.orbit[:, 0], a.orbit[:, 1], "k+", ms=10)
        print(f"basin {name}: {b.counts['converged']} of {b.counts['total']} cells converge "
              f"({len(b.attractors)} attractor(s)), {b.counts['fell']} fall")
    axes[0].set_ylabel(basins["passive"].axes[1].name + " [rad/s]")
    fig.suptitle(f"basins of attraction at slope {SLOPE} rad")
    fig.tight_layout()
    fig.savefig(out / "basins.png", dpi=150)
    plt.close(fig)
    print(f"basins: {args.cells} x {args.cells} cells each, {time.monotonic() - t0:.1f} s")
    print(f"wrote {out / 'bifurcation.png'} and {out / 'basins.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
