#!/usr/bin/python3
"""NFS against the weak-plane angle beta, with the paper's measured points (Table 1) when the rock has them.

usage: /usr/bin/python3 tools/plot/plot_nfs.py RUN_DIR/summary.json [--table1 ../shared/data/table1_brazilian_tests.csv]
       [--rock "Boryeong shale"] [-o nfs.png]
Reads `angles_deg`, `nfs`, `sigma_t_Pa`, `sigma_t_sd_Pa`, `rock` and `trend` from a brazilian or sweep summary.
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def table1_curve(path, rock):
    beta, s = [], []
    with open(path) as f:
        rows = csv.reader(line for line in f if not line.startswith("#"))
        next(rows)
        for r in rows:
            if r[2].strip().lower() == rock.strip().lower():
                beta.append(float(r[5]))
                s.append(float(r[6]))
    if not s:
        return None
    m = max(s)
    return beta, [v / m for v in s]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("summary")
    ap.add_argument("--table1", default=os.path.join(os.path.dirname(__file__), "../../../shared/data/table1_brazilian_tests.csv"))
    ap.add_argument("--rock", default=None, help="Table 1 rock name (default: the summary's rock)")
    ap.add_argument("-o", "--output", default=None)
    a = ap.parse_args()
    with open(a.summary) as f:
        s = json.load(f)
    beta, nfs = s["angles_deg"], s["nfs"]
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot(beta, nfs, "o-", color="k", label=f"Stratum (trend {s.get('trend', '?')})")
    rock = a.rock or s.get("rock", "")
    if rock and os.path.exists(a.table1):
        t = table1_curve(a.table1, rock)
        if t:
            ax.plot(t[0], t[1], "s--", color="tab:red", mfc="none", label=f"Table 1: {rock}")
    ax.set_xlabel("weak-plane angle β [deg]")
    ax.set_ylabel("normalised failure strength NFS [-]")
    ax.set_xlim(-2, 92)
    ax.set_ylim(0, 1.1)
    ax.set_xticks(range(0, 91, 15))
    ax.grid(alpha=0.3)
    ax.legend()
    out = a.output or os.path.join(os.path.dirname(os.path.abspath(a.summary)), "nfs.png")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print(out)


if __name__ == "__main__":
    sys.exit(main())
