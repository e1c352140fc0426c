#!/usr/bin/python3
"""Plots of a `stratum calibrate` run (issue 8): each stage's runs against its target, and the final NFS
curve against the target NFS.

usage: /usr/bin/python3 tools/plot/plot_calibration.py OUT_DIR/summary.json [-o OUT_DIR]
writes calibration_stages.png (one panel per stage: the value reached at each run of the stage's search,
the target and the tolerance band; the pass is the marker) and, when the targets have an NFS curve,
calibration_nfs.png (achieved NFS and target NFS against beta).
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Display unit and label of each stage's value (SI in summary.json).
STAGES = {
    "E0": (1e9, "E0 [GPa]", "flat_joint.effective_modulus [GPa]", 1e9),
    "E90": (1e9, "E90 [GPa]", "smooth_joint.normal_stiffness [GPa/m]", 1e9),
    "sigma_t_90": (1e6, "sigma_t(90 deg) [MPa]", "flat_joint.tensile_strength [MPa]", 1e6),
    "nfs": (1.0, "NFS RMS error [-]", "run of the stage", 1.0),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("summary")
    ap.add_argument("-o", "--outdir", default=None, help="directory of the PNGs (default: the summary's)")
    a = ap.parse_args()
    with open(a.summary) as f:
        s = json.load(f)
    outdir = a.outdir or os.path.dirname(os.path.abspath(a.summary))
    targets = {t["name"]: t for t in s["targets"]}
    stages = [st for st in s.get("stages", []) if st["points"]]
    names = [n for n in STAGES if any(st["stage"] == n for st in stages)]
    if names:
        fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.6), squeeze=False)
        for ax, name in zip(axes[0], names):
            scale, ylabel, _, _ = STAGES[name]
            k = 0
            for st in (x for x in stages if x["stage"] == name):
                col = -1  # the value is the last entry of each point
                ys = [p[col] / scale for p in st["points"]]
                xs = list(range(k, k + len(ys)))
                ax.plot(xs, ys, "o-", label=f"pass {st['pass']} ({st['status']})")
                k += len(ys)
            tname = "nfs_rms" if name == "nfs" else name
            if tname in targets:
                t = targets[tname]
                if name == "nfs":
                    ax.axhspan(0.0, t["tolerance"], color="tab:green", alpha=0.2, label="tolerance")
                else:
                    v = t["target"] / scale
                    ax.axhline(v, color="k", lw=1, label="target")
                    ax.axhspan(v * (1 - t["tolerance"]), v * (1 + t["tolerance"]), color="tab:green", alpha=0.2,
                               label="tolerance")
            ax.set_xlabel("evaluation of the stage (start first)")
            ax.set_ylabel(ylabel)
            ax.set_title(name)
            ax.legend(fontsize=7)
        fig.suptitle(f"calibration of {s['start_rock']}: {s['runs']} runs, {s['wall_s']:.0f} s")
        fig.tight_layout()
        out = os.path.join(outdir, "calibration_stages.png")
        fig.savefig(out, dpi=120)
        print(out)
    nfs = s.get("nfs")
    if nfs:
        fig, ax = plt.subplots(figsize=(5, 4))
        ax.plot(nfs["angles_deg"], nfs["target"], "s", color="tab:red", label="target")
        if nfs["achieved"]:
            rms = targets.get("nfs_rms", {}).get("achieved", float("nan"))
            ax.plot(nfs["angles_deg"], nfs["achieved"], "o-", color="k", label=f"calibrated (RMS {rms:.3f})")
        ax.set_xlabel("beta [deg]")
        ax.set_ylabel("NFS = sigma_beta / max sigma_beta")
        ax.set_ylim(0, 1.1)
        ax.set_title(f"{s['calibrated_rock']}")
        ax.legend()
        fig.tight_layout()
        out = os.path.join(outdir, "calibration_nfs.png")
        fig.savefig(out, dpi=120)
        print(out)


if __name__ == "__main__":
    main()
