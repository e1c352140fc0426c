#!/usr/bin/python3
"""Figure of the interface pulse test (issue 6 verification item 4,
tests/coupling/test_interface_pulse.cpp): the probe velocity 1 m from the centre of the DEM block against
time, for each grid/DEM impedance ratio; the incident pulse (~0.19 ms) and its reflection from the
DEM/grid interface (~0.56 ms), with the measured and the plane-wave reflection coefficients.

usage: /usr/bin/python3 tools/plot/plot_interface_pulse.py build/.../tests/interface_pulse.csv [-o FILE.png]
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("-o", "--output", default=None)
    a = ap.parse_args()
    runs = {}
    with open(a.csv) as f:
        rows = [r for r in f if not r.startswith("#")]
    for r in csv.DictReader(rows):
        key = (int(r["axis"]), float(r["impedance_ratio"]))
        runs.setdefault(key, ([], []))
        runs[key][0].append(float(r["time_s"]) * 1e3)
        runs[key][1].append(float(r["velocity_m_s"]))
    fig, ax = plt.subplots(figsize=(7.0, 4.0))
    for (axis, z), (t, v) in sorted(runs.items()):
        inc = max((x for x, tt in zip(v, t) if tt < 0.40), key=abs)
        ref = max((x for x, tt in zip(v, t) if tt > 0.45), key=abs)
        r_meas = -ref / inc
        r_exp = (z - 1.0) / (z + 1.0)
        side = "flat side" if axis == 1 else "zig-zag side"
        ax.plot(t, v, label="Z_grid/Z_DEM = %.2g (%s): R = %.3f (plane wave %.3f)" % (z, side, r_meas, r_exp),
                linestyle="-" if axis == 1 else "--")
    ax.axvspan(0.45, 0.85, color="0.9", zorder=0)
    ax.set_xlabel("time after the pulse [ms]")
    ax.set_ylabel("probe velocity along the pulse [m/s]")
    ax.set_title("compressive pulse crossing the DEM/grid interface (reflection window shaded)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    out = a.output or os.path.join(os.path.dirname(os.path.abspath(a.csv)), "interface_pulse.png")
    fig.savefig(out, dpi=130)
    print("wrote", out)


if __name__ == "__main__":
    main()
