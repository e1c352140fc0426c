#!/usr/bin/python3
"""Crack map coloured as in the paper: FJ tension red, FJ shear cyan, SJ tension black, SJ shear blue.

usage: /usr/bin/python3 tools/plot/plot_cracks.py CRACKS.csv [--radius R_m] [-o cracks.png]
Reads a cracks.csv (columns: x_m,y_m,nx,ny,type,step,time_s with type one of fj_tension, fj_shear,
sj_tension, sj_shear). Each crack is drawn as a short segment across the bond normal.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

COLOURS = {"fj_tension": "red", "fj_shear": "cyan", "sj_tension": "black", "sj_shear": "blue"}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cracks")
    ap.add_argument("--length", type=float, default=None, help="segment length [m] (default: 1/150 of the extent)")
    ap.add_argument("-o", "--output", default=None)
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.cracks)))
    fig, ax = plt.subplots(figsize=(5, 5))
    if rows:
        xs = [float(r["x_m"]) for r in rows]
        ys = [float(r["y_m"]) for r in rows]
        extent = max(max(xs) - min(xs), max(ys) - min(ys), 1e-12)
        half = 0.5 * (a.length or extent / 150.0)
        for kind, colour in COLOURS.items():
            segs = []
            for r in rows:
                if r["type"] != kind:
                    continue
                x, y, nx, ny = float(r["x_m"]), float(r["y_m"]), float(r["nx"]), float(r["ny"])
                tx, ty = -ny, nx  # the crack lies across the bond normal, along the interface
                segs.append([(x - half * tx, y - half * ty), (x + half * tx, y + half * ty)])
            if segs:
                ax.add_collection(LineCollection(segs, colors=colour, linewidths=1.2, label=f"{kind} ({len(segs)})"))
        ax.set_xlim(min(xs) - 2 * half, max(xs) + 2 * half)
        ax.set_ylim(min(ys) - 2 * half, max(ys) + 2 * half)
        ax.legend(fontsize=7, loc="upper right")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    out = a.output or os.path.splitext(a.cracks)[0] + ".png"
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
