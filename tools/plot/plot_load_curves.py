#!/usr/bin/python3
"""Platen force against platen travel for every specimen of a Brazilian or UCS run.

usage: /usr/bin/python3 tools/plot/plot_load_curves.py RUN_DIR [-o load_curves.png]
Reads RUN_DIR/**/load_curve.csv (columns: step,time_s,travel_m,force_top_N_per_m,force_bottom_N_per_m,
force_filtered_N_per_m).
"""
import argparse
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("-o", "--output", default=None)
    a = ap.parse_args()
    files = sorted(glob.glob(os.path.join(a.run_dir, "**", "load_curve.csv"), recursive=True))
    if not files:
        print(f"no load_curve.csv under {a.run_dir}", file=sys.stderr)
        return 1
    fig, ax = plt.subplots(figsize=(6, 4))
    for f in files:
        d = np.genfromtxt(f, delimiter=",", names=True)
        label = os.path.basename(os.path.dirname(f))
        ax.plot(d["travel_m"] * 1e3, d["force_filtered_N_per_m"] / 1e3, label=label)
    ax.set_xlabel("platen travel [mm]")
    ax.set_ylabel("platen force [kN/m]")
    ax.grid(alpha=0.3)
    if len(files) <= 14:
        ax.legend(fontsize=7)
    out = a.output or os.path.join(a.run_dir, "load_curves.png")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
