#!/usr/bin/env python3
"""The paper's Fig. 6 from Python: the safety function f and its threshold
f_min over the paper scenario, with the scaling (S) and impedance (I) phases
shaded, drawn with matplotlib from `import safecell`.

    PYTHONPATH=build/python python3 examples/fig6.py [--out fig6.png] [--perception ideal]
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")  # headless: a PNG, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import safecell  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PHASE_COLOURS = {"scaling": "#dbe8ff", "impedance": "#ffdcdc", "avoidance": "#ffdcdc",
                 "failsafe": "#ffe6c8", "standstill": "#e4e4e4"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=os.path.join(HERE, "..", "scenarios", "paper.yaml"))
    ap.add_argument("--perception", default="ideal", choices=["ideal", "watchers"])
    ap.add_argument("--out", default="fig6.png")
    args = ap.parse_args()

    run = safecell.run(args.scenario, perception=args.perception)
    ts = run.timeseries
    t, f, f_min = ts["t"], ts["f"], ts["f_min"]

    fig, ax = plt.subplots(figsize=(9, 3.6), dpi=120)
    for phase in run.summary.get("phases") or []:
        colour = PHASE_COLOURS.get(phase["state"], "#eeeeee")
        ax.axvspan(phase["t_start"], phase["t_end"], color=colour, lw=0)
        label = "S" if phase["state"] == "scaling" else phase["state"][0].upper()
        ax.text(0.5 * (phase["t_start"] + phase["t_end"]), 0.97, label, transform=ax.get_xaxis_transform(),
                ha="center", va="top", fontsize=9)
    ax.plot(t, f, color="tab:blue", lw=1.4, label="f")
    ax.plot(t, f_min, color="tab:red", lw=1.4, label="f_min")
    finite = f[np.isfinite(f)]
    ax.set_ylim(0, min(15.0, 1.1 * float(finite.max())) if finite.size else 15.0)
    ax.set_xlim(float(t[0]), float(t[-1]))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("f")
    ax.set_title(f"Safety function and its minimum ({run.summary['scenario']}, {args.perception} perception): "
                 f"verdict {run.verdict}", fontsize=10)
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"fig6.py: wrote {args.out} ({len(t)} rows, f >= {np.nanmin(f):.3f}, f_min {np.nanmax(f_min):.3f})")


if __name__ == "__main__":
    main()
