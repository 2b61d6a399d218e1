#!/usr/bin/env python3
"""The paper's scenario from Python (docs/python.md): plan it with tlqr, execute the T-LQR
policy on 100 noisy runs and, for comparison, the nominal controls alone (open loop) on the
same noise, and draw both in the (px, py) plane with matplotlib.

    PYTHONPATH=build/python python3 examples/python/paper.py --out paper.png

Without --out the figure opens in a window (with MPLBACKEND=Agg nothing is shown).
"""
import argparse
import pathlib

import matplotlib.pyplot as plt
import numpy as np

import tlqr

HERE = pathlib.Path(__file__).resolve().parent


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--request", default=str(HERE.parent / "paper.json"), help="request JSON")
    ap.add_argument("--runs", type=int, default=100, help="noisy runs of each policy")
    ap.add_argument("--eps", type=float, default=0.1, help="noise level (sigma = eps * max ||u^o||)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the first run (+1 per run)")
    ap.add_argument("--out", help="PNG file to write (default: show the figure)")
    a = ap.parse_args()

    plan = tlqr.solve(pathlib.Path(a.request).read_text())
    if not plan.ok:
        raise SystemExit(f"paper.py: {plan.status}: {plan.message}")
    print(f"plan: {plan.model}, K={plan.horizon}, cost {plan.cost:.4f}, solver {plan.solver}, "
          f"{plan.solve_time_ms:.1f} ms")

    closed = [tlqr.simulate(plan, a.eps, a.seed + j) for j in range(a.runs)]
    opened = [tlqr.simulate(plan, a.eps, a.seed + j, closed_loop=False) for j in range(a.runs)]
    nmse_c = np.array([r.nmse for r in closed])
    nmse_o = np.array([r.nmse for r in opened])
    print(f"{a.runs} runs at eps {a.eps} (sigma {closed[0].sigma:.4g}): NMSE closed loop "
          f"{nmse_c.mean():.3f} % +- {nmse_c.std(ddof=1) / np.sqrt(a.runs):.3f}, open loop "
          f"{nmse_o.mean():.3f} % +- {nmse_o.std(ddof=1) / np.sqrt(a.runs):.3f}")

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), sharex=True, sharey=True, layout="constrained")
    for ax, runs, title, colour, nmse in [
            (axes[0], closed, "T-LQR (closed loop)", "tab:blue", nmse_c),
            (axes[1], opened, "nominal controls (open loop)", "tab:red", nmse_o)]:
        for r in runs:
            ax.plot(r.states[:, 0], r.states[:, 1], color=colour, alpha=0.15, lw=0.8)
        ax.plot(plan.states[:, 0], plan.states[:, 1], "k-", lw=2, label="planned")
        ax.plot(*plan.states[0, :2], "ko", label="start")
        ax.plot(*plan.states[-1, :2], "k*", ms=12, label="goal")
        ax.set_title(f"{title}: NMSE {nmse.mean():.2f} %")
        ax.set_xlabel("px [m]")
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("py [m]")
    axes[0].legend(loc="best")
    fig.suptitle(f"{a.runs} noisy runs of the paper's car scenario, eps = {a.eps}")
    if a.out:
        fig.savefig(a.out, dpi=100, bbox_inches="tight")
        print(f"picture: {a.out}")
    else:
        plt.show()


if __name__ == "__main__":
    main()
