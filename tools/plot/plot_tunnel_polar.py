#!/usr/bin/python3
"""Polar plot of a `kind = "tunnel"` run (issue 6 outputs): the damaged-zone depth per 10 deg sector
(crack radius minus tunnel radius, cracks formed after the excavation started), the damaged-zone
orientation (principal axis of the crack positions), the layer direction and the layer normal.

usage: /usr/bin/python3 tools/plot/plot_tunnel_polar.py OUT_DIR [OUT_DIR ...] [-o FILE.png]
reads OUT_DIR/summary.json (damage_depth_m_by_sector, damage_orientation_deg, layer_angle_deg,
layered, lambda, tunnel_diameter_m) and writes OUT_DIR/damage_polar.png (one run) or FILE.png with one
panel per run. Angles are counter-clockwise from +x, as in the case files.
"""
import argparse
import json
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def panel(ax, s, title):
    depth = s["damage_depth_m_by_sector"]
    n = len(depth)
    width = 2.0 * math.pi / n
    centres = [(k + 0.5) * width for k in range(n)]
    ax.bar(centres, depth, width=width, bottom=0.0, color="tab:red", alpha=0.7, edgecolor="k",
           linewidth=0.4, label="damage depth")
    rmax = max(max(depth), 1e-3) * 1.15
    ax.set_ylim(0.0, rmax)

    def axis_line(deg, style, label):
        t = math.radians(deg)
        ax.plot([t, t], [0, rmax], style, label=label)
        ax.plot([t + math.pi, t + math.pi], [0, rmax], style)

    if s.get("damage_orientation_deg") is not None:
        axis_line(s["damage_orientation_deg"], "b-", "damage axis %.0f deg" % s["damage_orientation_deg"])
    if s.get("layered", False):
        th = s["layer_angle_deg"]
        axis_line(th, "k--", "layers %.0f deg" % th)
        axis_line(th + 90.0, "g:", "layer normal %.0f deg" % ((th + 90.0) % 180.0))
    ax.set_title(title, fontsize=9)
    ax.legend(loc="lower left", bbox_to_anchor=(-0.25, -0.32), fontsize=7, frameon=False)
    ax.tick_params(labelsize=7)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="output directories of tunnel runs")
    ap.add_argument("-o", "--output", default=None, help="PNG file (default: RUN/damage_polar.png)")
    a = ap.parse_args()
    summaries = []
    for d in a.runs:
        with open(os.path.join(d, "summary.json")) as f:
            summaries.append((d, json.load(f)))
    n = len(summaries)
    fig, axes = plt.subplots(1, n, figsize=(4.0 * n, 4.4), subplot_kw={"projection": "polar"},
                             squeeze=False)
    for ax, (d, s) in zip(axes[0], summaries):
        kind = ("theta = %.0f deg" % s["layer_angle_deg"]) if s.get("layered") else "homogeneous"
        title = "%s, lambda = %.2g\n%s\ndepth [m] beyond the %.1f m tunnel wall" % (
            kind, s["lambda"], os.path.basename(os.path.normpath(d)), 0.5 * s["tunnel_diameter_m"])
        panel(ax, s, title)
    fig.tight_layout()
    out = a.output or os.path.join(summaries[0][0], "damage_polar.png")
    fig.savefig(out, dpi=130)
    print("wrote", out)


if __name__ == "__main__":
    main()
