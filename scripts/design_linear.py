#!/usr/bin/env python3
"""A per-step linear feedback for rough ground: the discrete LQR of the step map's linearisation at
the passive period-1 gait, written as a `linear:FILE` controller (docs/control.md).

    s_{k+1} - s* = A (s_k - s*) + B u_k + E (slope_k - slope)     A = dP/ds, B = dP/du, E = dP/dslope

The gain minimises sum (s - s*)' Q (s - s*) + r u^2 with Q = I: the Riccati equation is iterated to
its fixed point (A is stable, so it converges from P = Q). The slope term is the disturbance the
gain rejects; the controller does not see the slope itself (the format has no slope input), so
this is the state-feedback design, not a preview. Usage:

    PYTHONPATH=build/python python3 scripts/design_linear.py --slope 0.078 --r 1.0 --umax 1.0 --out lqr.json
"""
import argparse
import json
import sys

import numpy as np
import saunter


def lqr_gain(a, b, q, r, iterations=10000, tol=1e-13):
    p = q.copy()
    for _ in range(iterations):
        k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
        nxt = q + a.T @ p @ (a - b @ k)
        if np.max(np.abs(nxt - p)) <= tol * max(1.0, np.max(np.abs(p))):
            p = nxt
            break
        p = nxt
    else:
        raise RuntimeError("the Riccati iteration did not converge")
    return -np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)  # u = K (s - s*)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="arc-foot")
    ap.add_argument("--slope", type=float, default=0.078)
    ap.add_argument("--r", type=float, default=1.0, help="torque weight r (> 0) against Q = I")
    ap.add_argument("--umax", type=float, default=1.0, help="torque limit [N m] (> 0)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    if not a.r > 0 or not a.umax > 0:
        sys.exit("design_linear.py: --r and --umax must be > 0")
    fp = saunter.fixed_point(model=a.model, slope=a.slope)
    if fp.gait is None or not fp.gait.stable:
        sys.exit(f"design_linear.py: no stable passive period-1 gait at slope {a.slope}")
    s_star = np.asarray(fp.gait.state, dtype=float)
    j = saunter.StepMap(a.model).jacobian(s_star, a.slope)
    A, B = np.asarray(j.dP_ds), np.asarray(j.dP_du).reshape(-1, 1)
    K = lqr_gain(A, B, np.eye(len(s_star)), np.array([[a.r]]))
    closed = np.linalg.eigvals(A + B @ K)
    doc = {"type": "linear", "u0": 0.0, "K": [float(v) for v in K.ravel()],
           "s_star": [float(v) for v in s_star], "u_max": a.umax}
    with open(a.out, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(f"open loop |multipliers| {np.sort(np.abs(np.linalg.eigvals(A)))[::-1]}, closed loop {np.sort(np.abs(closed))[::-1]}")
    print(f"K = {K.ravel()}, wrote {a.out}")


if __name__ == "__main__":
    main()
