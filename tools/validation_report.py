#!/usr/bin/python3
"""Writes docs/validation.md from the summaries of tools/validate.sh (issue 4 acceptance 1-5).

usage: tools/validation_report.py OUT_DIR docs/validation.md [--full]
Every figure is read from OUT_DIR/<run>/summary.json; runs that have not finished are listed as such.
"""
import json
from pathlib import Path
import os
import sys
import time


def load(out, name):
    p = os.path.join(out, name, "summary.json")
    if not os.path.exists(p):
        return None
    with open(p) as f:
        return json.load(f)


def library_moduli():
    """E_c [GPa] of each rock of cases/rocks.toml (the moduli note compares E0/E_c with the paper's)."""
    import tomllib
    lib = tomllib.loads((Path(__file__).resolve().parent.parent / "cases" / "rocks.toml").read_text())
    to_gpa = {"GPa": 1.0, "MPa": 1e-3, "Pa": 1e-9}

    def gpa(v):  # "46 GPa", or an SI number [Pa] (case files take both)
        if not isinstance(v, str):
            return float(v) * 1e-9
        x, unit = v.split()
        return float(x) * to_gpa[unit]
    return {r: gpa(t["flat_joint"]["effective_modulus"])
            for r, t in lib.items() if isinstance(t, dict) and "flat_joint" in t}


def poisson_from_history(out, run, beta, height):
    """nu = d(lateral strain)/d(axial strain) over 25-75 % of the peak, pre-peak, from history.csv
    (the same rule as scenario_ucs.cpp; recomputed here so the figure does not depend on the binary)."""
    import csv
    p = os.path.join(out, run, f"beta_{beta:02d}", "seed_1", "history.csv")
    if not os.path.exists(p):
        return None
    rows = list(csv.DictReader(open(p)))
    f = [float(r["force_filtered_N_per_m"]) for r in rows]
    peak = max(f)
    ip = f.index(peak)
    xs, ys = [], []
    for r, fi in zip(rows[:ip + 1], f[:ip + 1]):
        if 0.25 * peak <= fi <= 0.75 * peak:
            xs.append(float(r["travel_m"]) / height)
            ys.append(float(r["lateral_strain"]))
    n = len(xs)
    if n < 2:
        return None
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else None


def imbalance_from_history(out, run):
    """Median and 90th percentile over all discs of a run of |F_top - F_bot| / F on the pre-peak samples
    with F >= F_peak/2 (raw per-sample forces of history.csv)."""
    import csv
    import glob
    vals = []
    for p in glob.glob(os.path.join(out, run, "beta_*", "seed_*", "history.csv")):
        rows = list(csv.DictReader(open(p)))
        f = [float(r["force_filtered_N_per_m"]) for r in rows]
        if not f:
            continue
        peak = max(f)
        ip = f.index(peak)
        for r, fi in zip(rows[:ip + 1], f[:ip + 1]):
            if fi >= 0.5 * peak:
                t, b = float(r["force_top_N_per_m"]), float(r["force_bottom_N_per_m"])
                if t + b > 0:
                    vals.append(abs(t - b) / (0.5 * (t + b)))
    if not vals:
        return None
    vals.sort()
    return vals[len(vals) // 2], vals[int(0.9 * (len(vals) - 1))]


def host_log(out):
    """validate.sh's loadavg.log: run name -> (1-minute load average, cross-core round trip [ns] or
    None), as logged before each run."""
    p = os.path.join(out, "loadavg.log")
    rows = {}
    if os.path.exists(p):
        for line in open(p):
            f = line.split()
            if len(f) < 2:
                continue
            rt = float(f[4]) if len(f) > 4 and f[4] != "nan" else None
            rows[f[0]] = (float(f[1]), rt)
    return rows


def host_load(out):
    """The host's state before the runs, as a sentence."""
    rows = host_log(out)
    if not rows:
        return "The host's load during the runs was not logged."
    loads = [v[0] for v in rows.values()]
    text = (f"Host: 2 cores; the 1-minute load average before each of the {len(rows)} runs was "
            f"{min(loads):.2f}-{max(loads):.2f} (a run itself keeps both cores busy)")
    rts = [v[1] for v in rows.values() if v[1] is not None]
    if rts:
        text += (f"; the cross-core round trip (`stratum bench cores`) was {min(rts):.0f}-{max(rts):.0f} ns "
                 "(section 5 says what it does to the two-thread speed)")
    return text + "."


def round_trip_of(out, name):
    """' (round trip X ns before it)' for one run, or ''."""
    v = host_log(out).get(name)
    return f"; cross-core round trip {v[1]:.0f} ns before it" if v and v[1] is not None else ""


def u_depth(beta_deg, nfs):
    """The trend rule's U-shape measure (tools/stratum/nfs_trend.cpp rule 1: V above 0.3): the
    lowest NFS at 30-60 deg below the smaller of the means at beta <= 15 and beta >= 75 deg, with
    the rule's edge slack (angles come from radians: 30 deg -> 29.999999999999996)."""
    e = 1e-6
    lo = [x for a, x in zip(beta_deg, nfs) if a <= 15 + e]
    hi = [x for a, x in zip(beta_deg, nfs) if a >= 75 - e]
    mid = [x for a, x in zip(beta_deg, nfs) if 30 - e <= a <= 60 + e]
    return min(sum(lo) / len(lo), sum(hi) / len(hi)) - min(mid) if lo and hi and mid else float("nan")


def standard_error(values):
    """Standard error of the mean of `values` (0 for fewer than two)."""
    if len(values) < 2:
        return 0.0
    m = sum(values) / len(values)
    return (sum((v - m) ** 2 for v in values) / (len(values) - 1) / len(values)) ** 0.5


def pct(x):
    return f"{100.0 * x:+.1f} %"


def run_notes(out):
    """OUT_DIR/notes.md, kept beside the runs by hand (where runs were copied from, what shared the
    machine), so that a regenerated report keeps it; "" when absent."""
    p = Path(out) / "notes.md"
    return p.read_text().rstrip() + "\n" if p.exists() else ""


def variant(out):
    """The --set values validate.sh passed to every run (OUT_DIR/extra_sets.txt), as the header says them."""
    p = Path(out) / "extra_sets.txt"
    sets = [x for x in p.read_text().splitlines() if x] if p.exists() else []
    return (", and with " + ", ".join(f"`--set {x}`" for x in sets) + " on every run") if sets else ""


def main():
    out, md = sys.argv[1], sys.argv[2]
    full = "--full" in sys.argv
    L = []
    w = L.append
    w("# Validation: calibration runs (issue 4)\n")
    w(f"Generated by `tools/validate.sh{' --full' if full else ''}` on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} "
      f"from `{out}`. Mode: {'full (50 mm discs, 50 x 100 mm UCS, 3 seeds)' if full else 'quick (25 mm discs and 25 x 50 mm UCS with the paper grains R_min = 0.2 mm; Brazilian curves seeds 1-4, one UCS specimen per rock and angle)'}; "
      "platen speed 0.05 m/s per platen, f_stop = 0.7 (UCS 0.8), everything else as in the case files"
      f"{variant(out)}. "
      f"{host_load(out)} "
      "No parameter is tuned per angle. Every figure below is what the runs measured, misses included.\n")
    notes = run_notes(out)
    if notes:
        w(notes)

    def brazil_table(s):
        rows = ["| beta [deg] | sigma_t [MPa] | sd [MPa] | NFS | pattern | FJ crack fraction | stop | steps (all seeds) | slowest disc [s] |",
                "|---|---|---|---|---|---|---|---|---|"]
        for i, b in enumerate(s["angles_deg"]):
            sp = [d for d in s["specimens"] if abs(d["beta_deg"] - b) < 1e-6]
            stops = "/".join(sorted({d.get("stop_reason", "?") for d in sp})) or "?"
            rows.append(f"| {b:.0f} | {s['sigma_t_Pa'][i] * 1e-6:.3f} | {s['sigma_t_sd_Pa'][i] * 1e-6:.3f} | {s['nfs'][i]:.3f} | "
                        f"{s['pattern'][i]} | {s['fj_crack_fraction'][i]:.2f} | {stops} | {sum(d.get('steps', 0) for d in sp)} | "
                        f"{max((d.get('wall_s', 0) for d in sp), default=0):.1f} |")
        return "\n".join(rows) + "\n"

    # 1. case 0
    w("## 1. Table 3 case 0 (basic rock): trend III; LA for beta < 45, MF at 45-60, NLA at 75-90\n")
    c0 = load(out, "case0")
    if c0:
        size = "" if full else " --set specimen.diameter='\"25 mm\"'"
        seeds = ",".join(str(x) for x in c0["seeds"])
        w(f"`stratum run cases/brazilian/basic.toml{size} --set test.seeds=[{seeds}]` (sigma_t: mean over the seeds)\n")
        w(brazil_table(c0))
        exp = {0: "LA", 15: "LA", 30: "LA", 45: "MF", 60: "MF", 75: "NLA", 90: "NLA"}
        ok = sum(1 for b, p in zip(c0["angles_deg"], c0["pattern"]) if exp.get(round(b)) == p)
        w(f"\nMeasured trend **{c0['trend']}** (target III: {'met' if c0['trend'] == 'III' else 'MISSED'}); "
          f"patterns matching the paper: {ok}/{len(c0['angles_deg'])}. Quasi-static: max platen force imbalance "
          f"{c0['quasi_static']['force_balance_error_max']:.3f} (criterion 0.02), max mean unbalanced ratio "
          f"{c0['quasi_static']['unbalanced_ratio_mean_max']:.2e}, max kinetic/strain {c0['quasi_static']['kinetic_to_strain_max']:.3f}; "
          f"{len(c0['quasi_static']['warnings'])} warnings.")
        im = imbalance_from_history(out, "case0")
        if im:
            w(f" Per-sample platen imbalance over the same branch (history.csv, all angles): median {im[0]:.3f}, "
              f"90th percentile {im[1]:.3f}: the maximum comes from short bursts of cracking before the peak.\n")
    else:
        w("Not run (no summary).\n")

    # 2. case 2 and case 3
    w("## 2. Table 3 case 2 (phi_s = 0.1 -> III, 0.3 -> V, 0.4 -> I) and case 3 at sigma_c = c_b = 50 MPa (-> I, > 80 % FJ cracks)\n")
    w("| phi_s | trend | target | NFS by angle | patterns |\n|---|---|---|---|---|")
    for name, phis, target in (("case0", 0.1, "III"), ("case2_phis_0.3", 0.3, "V"), ("case2_phis_0.4", 0.4, "I")):
        s = load(out, name)
        if s:
            w(f"| {phis} | {s['trend']} | {target} ({'met' if s['trend'] == target else 'MISSED'}) | "
              f"{' '.join(f'{v:.2f}' for v in s['nfs'])} | {' '.join(s['pattern'])} |")
        else:
            w(f"| {phis} | not run | {target} | | |")
    w("")
    if c0:
        fj = c0["fj_crack_fraction"]
        w(f"Case 3 at sigma_c = c_b = 50 MPa has exactly the case-0 parameters (Table 3: case 0 is 50/50 MPa), so its "
          f"result is the case-0 run: trend {c0['trend']} (target I: {'met' if c0['trend'] == 'I' else 'MISSED'}), FJ crack "
          f"fraction per angle {' '.join(f'{v:.2f}' for v in fj)}, mean {sum(fj) / len(fj):.2f} (target > 0.80: "
          f"{'met' if sum(fj) / len(fj) > 0.8 else 'MISSED'}). The paper's own targets 1 (case 0 -> III) and 2 "
          "(case 3 at ratio 1 -> I) describe the same parameter set, so at most one of them can hold.\n")

    # 3. rocks
    w("## 3. Table 5 rocks: E0 / E90 (UCS, E50) against the paper's numerical Table 4, NFS trend and RMS against Table 1\n")
    w("| rock | E0 [GPa] | paper E0 | diff | E90 [GPa] | paper E90 | diff | nu(0) | trend | paper trend | NFS RMS vs Table 1 |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    nfs_rows, near, e0_ratio = [], [], {}
    ec = library_moduli()
    for r in ("poster_sandstone", "leubsdorfer_gneiss", "phyllite", "boryeong_shale", "slate"):
        u = load(out, "ucs_" + r)
        n = load(out, "nfs_" + r)
        cells = [r]
        if u:
            for k in ("E0", "E90"):
                e = u.get(k)
                if e:
                    cells += [f"{e['E50_Pa'] * 1e-9:.1f}", f"{e.get('paper_Pa', float('nan')) * 1e-9:.1f}",
                              pct(e["diff_vs_paper"]) if "diff_vs_paper" in e else "-"]
                else:
                    cells += ["-", "-", "-"]
            if u.get("E0") and r in ec:
                # Measured and the paper's E0 (Table 4, lab.paper_E0) over the library's Table 5 E_c.
                e0_ratio[r] = (u["E0"]["E50_Pa"] * 1e-9 / ec[r], u["E0"].get("paper_Pa", float("nan")) * 1e-9 / ec[r])
            nu = poisson_from_history(out, "ucs_" + r, 0, u["height_m"])
            cells.append(f"{nu:.3f}" if nu is not None else "-")
        else:
            cells += ["not run"] + ["-"] * 6
        if n:
            cells += [n["trend"], n.get("paper_trend", "-"),
                      f"{n['nfs_rms_vs_table1']:.3f}" if "nfs_rms_vs_table1" in n else "no Table 1 row"]
            depth = u_depth(n["angles_deg"], n["nfs"])
            nfs_rows.append(f"| {r} | {n['trend']} | {n.get('paper_trend', '-')} | "
                            f"{' '.join(f'{x:.2f}' for x in n['nfs'])} | {depth:.3f} | {' '.join(n['pattern'])} |")
            near.append((r, depth))
        else:
            cells += ["not run", "-", "-"]
        w("| " + " | ".join(cells) + " |")
    w("\nTarget: |diff| < 15 % for sandstone, phyllite, shale and slate; the gneiss row of Table 5 looks "
      "inconsistent (spec dem.md §0.3 item 4) and is reported anyway. Fig. 13 trends: I sandstone, II gneiss, "
      "III phyllite, IV shale, V slate.\n")
    # The curves behind the trend column, with the U-shape measure of the trend rule, so that a
    # reader sees how near a curve is to another class.
    if nfs_rows:
        w("| rock | trend | paper trend | NFS by angle (0-90 deg) | U depth (rule: V above 0.3) | patterns |")
        w("|---|---|---|---|---|---|")
        for row in nfs_rows:
            w(row)
        close = [f"{r} ({d:.3f})" for r, d in near if abs(d - 0.3) < 0.05]
        w("\nThe U depth is min(mean NFS at beta <= 15, mean at beta >= 75) - min NFS at 30-60 deg. On Table 1 the one V "
          "curve has 0.57 and every other curve at most 0.14, so the rule's 0.3 is not fitted to these runs. "
          + (f"Within 0.05 of it here: {', '.join(close)}; a curve just under it is classified by the other rules "
             "(a U without a systematic rise reads as I, because rule I bounds the trend line, not the range)."
             if close else "No curve here lies within 0.05 of it.") + "\n")

    # 4. speed
    w("## 4. Halving the platen speed (case 0)\n")
    a, b = load(out, "case0_speed_ref"), load(out, "case0_half_speed")
    if a and b and a["angles_deg"] == b["angles_deg"]:
        # change = (sigma_t(v/2) - sigma_t(v)) / sigma_t(v): what halving the default speed does.
        w(f"{'50' if full else '25'} mm discs, v = {a['platen_velocity_m_per_s']:g} m/s against "
          f"v/2 = {b['platen_velocity_m_per_s']:g} m/s, seeds {a['seeds']}:\n")
        w("| beta [deg] | mean sigma_t at v [MPa] (sd) | at v/2 [MPa] (sd) | change of the mean | per-disc changes |")
        w("|---|---|---|---|---|")
        per_disc = {}
        for sa in a["specimens"]:
            for sb in b["specimens"]:
                if sa["beta_deg"] == sb["beta_deg"] and sa["seed"] == sb["seed"]:
                    per_disc.setdefault(sa["beta_deg"], []).append((sb["sigma_t_Pa"] - sa["sigma_t_Pa"]) / sa["sigma_t_Pa"])
        worst = 0.0
        for k, beta in enumerate(a["angles_deg"]):
            ma, mb = a["sigma_t_Pa"][k], b["sigma_t_Pa"][k]
            ch = (mb - ma) / ma
            worst = max(worst, abs(ch))
            discs = " ".join(pct(c) for c in per_disc.get(beta, []))
            w(f"| {beta:g} | {ma * 1e-6:.3f} ({a['sigma_t_sd_Pa'][k] * 1e-6:.3f}) | {mb * 1e-6:.3f} "
              f"({b['sigma_t_sd_Pa'][k] * 1e-6:.3f}) | {pct(ch)} | {discs} |")
        changes = [c for cs in per_disc.values() for c in cs]
        sem = standard_error(changes)
        w(f"\nLargest change of a seed mean: {100 * worst:.1f} % (target < 3 %: {'met' if worst < 0.03 else 'MISSED'}); "
          f"steps {a['steps']} at v, {b['steps']} at v/2. A single disc's change is larger than the criterion and "
          "of either sign (its crack path differs between the two runs), so the criterion is read on seed means; "
          f"the standard error of the mean per-disc change over all {len(changes)} discs is {100 * sem:.1f} %, "
          "so the means resolve the 3 % criterion only roughly.\n")
    else:
        w("Not run.\n")
    a, b = load(out, "speed50_ref"), load(out, "speed50_half_speed")
    if a and b:
        # The paper's size: the seed mean at beta = 90 deg, as above; per-disc changes listed.
        da = {d["seed"]: d for d in a["specimens"]}
        db = {d["seed"]: d for d in b["specimens"]}
        seeds = [k for k in sorted(da) if k in db]
        ma = sum(da[k]["sigma_t_Pa"] for k in seeds) / len(seeds)
        mb = sum(db[k]["sigma_t_Pa"] for k in seeds) / len(seeds)
        ch = (mb - ma) / ma  # as above: (v/2 - v) / v
        at_v = " ".join(f"{da[k]['sigma_t_Pa'] * 1e-6:.3f}" for k in seeds)
        at_half = " ".join(f"{db[k]['sigma_t_Pa'] * 1e-6:.3f}" for k in seeds)
        changes = [(db[k]["sigma_t_Pa"] - da[k]["sigma_t_Pa"]) / da[k]["sigma_t_Pa"] for k in seeds]
        discs = " ".join(pct(c) for c in changes)
        sem = standard_error(changes)
        first_four = ""
        if len(seeds) > 4:
            # The four-seed figure of earlier reports, to show how far a small seed set moves it.
            f4 = seeds[:4]
            c4 = (sum(db[k]["sigma_t_Pa"] for k in f4) - sum(da[k]["sigma_t_Pa"] for k in f4)) / sum(
                da[k]["sigma_t_Pa"] for k in f4)
            first_four = f" Seeds {f4} alone: {pct(c4)}."
        w(f"Paper size (50 mm, {a['specimens'][0]['n_particles']} grains for seed {seeds[0]}), beta = 90 deg, seeds {seeds}: "
          f"sigma_t at v = {at_v} MPa (mean {ma * 1e-6:.3f}); "
          f"at v/2 = {at_half} MPa (mean {mb * 1e-6:.3f}). "
          f"Change of the seed mean {pct(ch)} (target < 3 %: {'met' if abs(ch) < 0.03 else 'MISSED'}); per disc {discs}; "
          f"steps {a['steps']} at v, {b['steps']} at v/2; standard error of the mean per-disc change "
          f"{100 * sem:.1f} % over {len(seeds)} discs." + first_four + "\n")
    else:
        w("The 50 mm pair (speed50_ref, speed50_half_speed) has not run.\n")
    if a or b:
        w("The full study (v, v/2, v/4 and two particle sizes): `stratum run cases/brazilian/convergence_basic.toml`.\n")

    # 5. performance
    w("## 5. Performance (target: one disc < 20 s, a 7-angle curve with one seed < 2.5 min on 2 cores)\n")
    if c0:
        w(f"7-angle curve, {len(c0['seeds'])} seed(s), {'50' if full else '25'} mm disc: {c0['wall_s']:.1f} s wall including genesis "
          f"(slowest disc {c0['disc_wall_s_max']:.1f} s, four discs in flight on the two cores, run.specimens_per_thread = 2).")
    def cached(name):
        log = Path(out) / f"{name}.log"
        return log.exists() and "from the packing cache" in log.read_text()
    p = load(out, "perf_disc50")
    if p:
        d = p["specimens"][0]
        how = "its packing read from the packing cache" if cached("perf_disc50") else "with its genesis"
        w(f" One paper-size 50 mm disc (beta = 90 deg), {how}: {d['wall_s']:.1f} s loading + {d['genesis_wall_s']:.1f} s genesis, "
          f"{d['steps']} steps, {d['n_particles']} particles, sigma_t = {d['sigma_t_Pa'] * 1e-6:.3f} MPa "
          f"({p['wall_s']:.1f} s wall for the run{round_trip_of(out, 'perf_disc50')}; "
          f"target < 20 s: {'met' if p['wall_s'] < 20 else 'MISSED'}).")
    else:
        w(" The 50 mm single-disc timing run did not finish in this session.")
    pw = load(out, "perf_disc50_warm")
    if pw:
        d = pw["specimens"][0]
        how = "its packing read from the packing cache" if cached("perf_disc50_warm") else "with its genesis (the cache missed)"
        w(f" The same disc run again on the packing cache of the first (`--packing-cache`), {how}: "
          f"{pw['wall_s']:.1f} s wall ({d['wall_s']:.1f} s loading + {d['genesis_wall_s']:.3f} s for the packing"
          f"{round_trip_of(out, 'perf_disc50_warm')}; sigma_t = {d['sigma_t_Pa'] * 1e-6:.3f} MPa, "
          f"{'the same' if p and d['sigma_t_Pa'] == p['specimens'][0]['sigma_t_Pa'] else 'NOT the same'} as the first run).")
    c50 = load(out, "perf_curve50")
    if c50:
        gen = max(d["genesis_wall_s"] for d in c50["specimens"])
        w(f" 7-angle curve, one seed, 50 mm discs: {c50['wall_s']:.1f} s wall including {gen:.1f} s genesis "
          f"(slowest disc {c50['disc_wall_s_max']:.1f} s, {c50['steps']} steps in all, four discs in flight on the two cores, run.specimens_per_thread = 2"
          f"{round_trip_of(out, 'perf_curve50')}; target < 150 s: {'met' if c50['wall_s'] < 150 else 'MISSED'}).")
    w("\n")
    w("## Notes: how the figures were made, what was tried, what is missing\n")
    w("- Sections 1-5 ran at the loading's default timestep safety factor, 1.13 since session 11 "
      "(`run.timestep_safety`; PFC's 0.8 before). The audits and the tried-and-not-kept runs quoted "
      "below are of sessions 5-10 and ran at 0.8; their figures are those runs'.")
    # The smooth-joint audit (session 5) was measured with a probe outside this report's runs; its
    # text lives beside the report and is included verbatim.
    audit = Path(__file__).resolve().parent.parent / "docs" / "validation_sj_audit.md"
    if audit.exists():
        w(audit.read_text().rstrip())
    w("- Peak and stop: the peak is the maximum of the 200-step moving average of F = (F_top + F_bot)/2; the run "
      "stops when that average has stayed below f_stop F_peak for 1000 steps and 0.05 % of D of platen travel. "
      "The travel condition was added after a 25 mm disc at beta = 0 stopped at 0.98 MPa with a single SJ shear "
      "crack: the grain under the top platen slid along the joint plane through the load point (offset 0, spec §9) "
      "and the top force dropped for a few um of travel. That run used an earlier genesis (coordination 2.5, 34 % "
      "floaters); with the genesis of the runs above (coordination 3.7, 4 % floaters) the artefact did not recur.")
    w("- Quasi-static monitoring: the platen force balance compares the moving averages of the two platen forces "
      "over the pre-peak branch above F_peak/2. At 0.05 m/s per platen it exceeds the 2 % criterion of spec §1.6 "
      "on most discs (see the warnings in each summary.json); the unbalanced-force ratio (~2e-3) and the "
      "kinetic/strain energy ratio (< 0.01) pass. Acceptance 4 measures what the speed does to sigma_t directly.")
    w("- Centre stress of an unjointed disc (spec §10.7): a 20 mm disc (1163 grains, same genesis as above) gave "
      "-sigma_xx/(2F/(pi D)) = 0.946 and sigma_yy/sigma_xx = -2.974 at 0.5 F_peak in a circle of radius 5<R> "
      "(point-load solution: 1 and -3); the integration test (tests/driver/test_brazilian_scenario.cpp, later genesis) "
      "measured 0.938 and -2.885 and asserts 15 % and 25 %.")
    w("- Table 3 case 0 and case 3 at sigma_c/sigmabar_c = 1 are the same parameter set (SJ sigma_c = c_b = 50 MPa, "
      "k = 1e14 Pa/m, stiffer than the FJ it replaces, spec §3.8c): the paper states trend III for the first and "
      "trend I with > 80 % FJ cracks for the second. The runs here behave like the second.")
    w("- Gapped pairs (session 18): every rock of cases/rocks.toml sets `rock.flat_joint.bond_gapped_pairs = true`: "
      "a pair within the installation gap g_ratio min(R) that does not touch is a bonded or slit flat joint like a "
      "touching one, installed stress-free with its notional surfaces in contact, instead of an open, unbonded "
      "type-G joint (spec dem.md §3.2 marks the latter as its own inference [I]; the code default stays false). "
      "Why: (1) PFC's flat-jointed material, as recalled in docs/validation_fj_audit.md §3 (from memory: the Itasca "
      "page could not be read in full), assigns the element types by fraction, not by the ball gap, and the paper "
      "gives only phi_s; (2) only this reading gives the paper's §4.1 g_ratio effect (sigma_t of the "
      "unjointed 25 mm disc 7.09, 9.20, 12.50, 14.18 MPa at g_ratio 0, 0.1, 0.3, 0.5; with open G joints a larger "
      "g_ratio weakens the matrix: docs/validation_fj_audit.md §3); (3) with the paper's FJ strengths it puts "
      "sigma_t(90) within about 20 % of Table 1 for sandstone, shale and slate, where open G joints left it 34-50 % "
      "low. Measured with the gapped pairs open, the previous reports gave: quick mode (out/validation_s16b) case 0 "
      "IV, phi_s 0.3 / 0.4 IV / IV, E0 / E90 -41.1 / -40.2, -81.0 / -78.6, -8.2 / -4.1, +20.4 / +81.0, "
      "-44.0 / -34.9 %, trends II III II II I, NFS RMS 0.093 / 0.213 / - / 0.117 / 0.170; paper size "
      "(out/validation_full_s17) case 0 IV, phi_s III / III, E0 / E90 -36.2 / -36.3, -80.0 / -78.3, -6.0 / -4.5, "
      "+23.6 / +83.2, -43.1 / -35.2 %, trends IV III II III I, NFS RMS 0.081 / 0.251 / - / 0.116 / 0.171. The "
      "sections above say what the switch did; `--set rock.flat_joint.bond_gapped_pairs=false` gives the former "
      "rock (`tools/validate.sh --set rock.flat_joint.bond_gapped_pairs=false --out DIR` repeats the former report "
      "in DIR; its case-0 run gave the former sigma_t bit for bit). The tunnel cases keep the pairs open, so that the DEM's moduli match the Table 6 grid "
      "(docs/tunnel_validation.md §16).")
    ratios = ", ".join(f"{r} {m:.2f} (paper {p:.2f})" for r, (m, p) in e0_ratio.items())
    w("- Moduli: E0 (loading along the layers, where the joints hardly take part) scales with E_c at fixed "
      "g_ratio and phi_s. Measured E0/E_c here: " + (ratios or "no uniaxial run") + ". Sandstone, phyllite and shale "
      "share g_ratio = 0.3 and phi_s = 0.1, and their measured ratios agree within a few per cent whatever their "
      "joint stiffness, whereas the paper's Table 4 / Table 5 pairs imply 0.93, 0.59 and 0.46 for them. In a model "
      "in which E0 is proportional to E_c at fixed g_ratio and phi_s, one ratio r serves all three: sandstone is "
      "within 15 % of Table 4 for r in 0.79-1.07, phyllite for 0.50-0.68, shale for 0.39-0.53, so sandstone "
      "cannot be met together with either of the others, and phyllite and shale together only for r in 0.50-0.53. "
      "With the gapped pairs bonded (r about 0.9) sandstone is met, with them open (0.56) phyllite was. Matching the others needs recalibrated E_c (`stratum calibrate`, "
      "docs/calibration.md), not Table 5's. The slate nu above 0.3 comes from its weakly bonded matrix (phi_s = 0.3, "
      "g_ratio = 0.1).")
    w("- Sizes: the quick mode uses 25 mm discs (1818 grains) and 25 x 50 mm UCS specimens with the paper's grains; "
      "the paper-size figures of sections 4 and 5 come from validate.sh's 50 mm runs, and `tools/validate.sh --full` "
      "runs every section at the paper's size (about an hour on this machine; its last report is docs/validation_full.md). Poisson's ratio is recomputed here from "
      "history.csv (lateral strain of the gauge grains on both faces).")
    w("- Where a 50 mm disc's time goes (section 5's run; `perf record`, docs/benchmarks.md): the loading is "
      "about 60,600 steps (64,080 for the basic rock since session 18 bonds its gapped pairs) at 0.05 m/s per platen and the default timestep safety factor 1.13 (84,815 at 0.8 "
      "before session 11); its step is about half bonded flat joints (in two-lane passes), a "
      "quarter the particle pass (integration, damping, gather), the rest the unbonded flat joints that are "
      "partly closed or slipping (scalar), the smooth joints and the Verlet pairs. The loop's monitoring "
      "(moving averages, stress, samples) is below 1 %. The genesis (4.7-6.7 s since session 14; 7-11 s "
      "before) is ~43,500 steps, most of them the relaxations before each sigma_0 measurement.")
    w("- What the speed-up work did (sessions 6-10; each step byte-identical in forces, cracks and load curves; "
      "`tests/dem/test_flat_joint.cpp` checks the lane passes against `update()` bit for bit). One 50 mm disc, "
      "seed 1, beta = 90 deg: 87 s (session 6: 67.2 s loading + 19.8 s genesis, one thread) -> 61.1 s (one "
      "thread) / 36.6 s (two) after the bonded flat joints ran in lanes and the strain energy was evaluated on "
      "sample steps only -> 47.2 s (one thread) / 30.7 s (two) after the open unbonded flat joints and the "
      "sample steps ran in lanes too and the unbalanced-force ratio used sqrt, not hypot. The 7-angle curve, "
      "one seed: 633.8 s -> 205.2 s -> 146.5 s (host in its fast state; ~160 s in its slow state) -> "
      "139.8-145.6 s in either state with four discs in flight on the two cores (session 10, "
      "`run.specimens_per_thread = 2`, the default: the seven discs end together after 3.5 disc times "
      "instead of four rounds whose last disc runs alone; 146.2 s with 1 in the same hour). The "
      "specimen slots are `std::thread`s and each disc's genesis and loading keep a second thread only "
      "while it measures faster (`dem::ThreadGovernor`, `run.dem_threads = 0`, the default), so a disc "
      "that runs alone, or the last one of a curve, takes both cores. Session 10 also put the flat and "
      "smooth joints on 256-contact blocks with the measured thread split (they had 1024-contact blocks "
      "split evenly, 9 / 8 blocks of a 50 mm disc's flat joints; a disc's ~1,000 smooth joints were one "
      "block): one disc's loading 21.2-22.3 s against 22.0-23.1 s in the fast state's rounds, the same "
      "in the slow state. Session 11 raised the loading's timestep safety factor from PFC's S = 0.8 to "
      "YADE's 1.13 = sqrt(2) x 0.8 (`run.timestep_safety`, docs/cases.md; the genesis keeps 0.8, so the "
      "packings are the same). Unlike the steps above this changes the trajectories: the four 50 mm discs "
      "of section 4 moved by -0.5, +0.3, -0.03 and 0.0 % (seed mean -0.06 %) in 29 % fewer loading steps, "
      "and one disc of the 50 mm curve by -5.8 % (another crack path), the others by 0.3-1.1 %. One disc: "
      "34.7 s against 44.3 s at 0.8, back to back in the slow state (round trip 364 ns). Session 12 put the "
      "flat and smooth joints in the storage order of their particles (`Simulation::"
      "sort_persistent_contacts_`; they had kept the installation's stable-id order, which the Morton "
      "re-sort scatters, so half of each thread's particle references were to the other thread's "
      "particles). This also changes the trajectories at round-off (the gather follows the contact "
      "order): the 50 mm seed-1 disc gives 6.233 against 6.150 MPa, and the seed means of sections 1-4 "
      "moved within their scatter. One disc, back to back in the slow state (round trip 386-423 ns): "
      "24.0 and 24.2 s against 35.7 and 36.3 s (loading 14.5 against 25.7 s). Session 14, bit for bit "
      "the same packings, load curves and cracks: the genesis's linear contacts take a frictionless pass "
      "(no shear update when mu = 0), its density-scaled masses and FIRE's velocity mixing run on both "
      "threads, the platen loop books the energy path integrals only on its sample steps, and all "
      "contact batches of a step run in one parallel loop. Back to back against session 13's build in "
      "the slow state (round trip 310-380 ns): one cold disc 20.7 and 20.9 s against 22.8 and 23.7 s "
      "(genesis 6.6 against 8.2-8.9 s, loading 13.6 against 14.1-14.2 s); on the packing cache 13.6-14.1 "
      "s against 14.2-14.5 s.")
    w("- Host dependence: until session 11 two threads gained 1.5x on this VM when its cross-core round trip "
      "was below ~170 ns and nothing when it was 300-400 ns (docs/benchmarks.md, sessions 7-11; `stratum bench "
      "cores` measures it, and validate.sh logs it before each run). Most of that was the scattered contact "
      "order above, whose cache lines crossed between the cores every step: with the joints sorted, a 50 mm "
      "disc's loading step on two threads takes 220 us against 555 us before, in the slow state (one thread: "
      "359 against 398 us), and the governor now keeps both threads in that state too. The genesis (a linear "
      "packing, not affected) still takes 7-9 s depending on the state. Session 13: the cold 50 mm disc of "
      "section 5 (genesis + loading) meets the 20 s target only when the host is in its fast state (19.8 s at "
      "a 100 ns round trip in this run); in the slow state it takes 23.2-23.4 s (390 ns, docs/benchmarks.md "
      "session 13). `--packing-cache` (docs/output.md) takes the genesis out of every run after the first "
      "with the same specimen: 14.7-15.0 s in either state, with the same sigma_t bit for bit. Session 14 "
      "(the speed-ups above): 17.7 s cold in the fast state (100 ns) and 19.8-21.5 s in the slow state "
      "(320-390 ns; section 5's run 21.5 s at 382 ns), so the cold disc still misses the target by up to "
      "1.5 s in the slow state. Session 15 (state captures of the platen loop into recycled storage, "
      "bitwise the same): 20.2-20.7 s cold and 13.3-13.7 s on the cache in the slow state (352-430 ns), "
      "still up to 0.7 s over the target cold. Session 16 (FIRE's velocity mixing in the next step's particle "
      "pass, `SimulationCore::defer_velocity_mix`, bitwise the same): back to back in the slow state (350-459 ns) "
      "20.04 / 20.72 s -> 19.80 / 19.70 s cold (genesis 6.5-6.6 s -> 6.2 s), 19.6-19.9 s in three more runs; "
      "16.4 -> 16.3 s in the fast state (95-98 ns).")
    w("- Section 4's 50 mm pair: until session 15 this script ran seeds 1-4 (-3.8 %, missed); sessions 12 and 15 "
      "ran seeds 5-8 and 9-16 by hand with the same commands (-1.5 % and -1.9 %), the same sigma_t per disc as "
      "above. One disc's change scatters with a standard deviation of about 3 % (another crack path: seed 4 "
      "-7.5 %, seed 16 +4.1 %), so four seeds leave the mean change a standard error of 1.5 %, half the "
      "criterion, and the script runs all sixteen since session 16. On them the criterion holds (-2.3 %, "
      "standard error 0.8 %); halving the speed lowers sigma_t by about 2-3 % at this size, so the default "
      "speed sits near the criterion's edge.")
    w("- Tried and not kept: (1) platen speed 0.1 m/s per platen (at S = 0.8): the 50 mm disc gave sigma_t = 6.884 MPa against "
      "6.182 MPa at 0.05 m/s (+11.4 %, 46,928 steps), so the default stays 0.05 m/s. (2) The closed unbonded "
      "(slit) flat joints in the lanes as well: slower (41 against 36 s for the disc's loading), because most "
      "unbonded contacts that are not open are partly open or slipping and were computed twice. (3) Genesis: "
      "ending a relaxation once the mean stress had settled (5 checks within 2 % of sigma_0) cut it from 43,500 "
      "to 35,000 steps but needed more servo iterations and gave a worse packing (floaters 5.1 % against 4.3 %, "
      "coordination 3.69 against 3.73), as the comment in genesis.cpp predicts (a packing measured before it "
      "settles reads high). (4) Two fixed DEM threads whatever the host does: with the other core busy the "
      "threads spin at every barrier (a 50 mm genesis took 124 s against 20 s on one thread); the governor "
      "replaced them. (5) Session 14, genesis: a coarse first sigma_0 installation (within 50 %, the floater "
      "round re-installing at 10 %) cut the steps of 50 mm discs, seeds 1-6, from 31,400-85,500 (mean 48,800) "
      "to 31,400-45,550 (mean 38,100) at the same quality (coordination 3.725 against 3.728, floaters 4.4 %), "
      "but it changes every packing, and on the new packing of one stability test (8 mm disc at 0.01 m/s) a "
      "burst of cracks before the peak took the platen imbalance to 7.9 %; it needs the full re-validation "
      "and was not adopted. Skipping the final sigma_0 check as well (21,400-35,400 steps) gave a worse "
      "packing (coordination 3.71, floaters 4.6 %). Block sums of FIRE's three sums on both threads saved 4 % "
      "of a genesis step (not bitwise: not kept alone). (6) Session 15: a thread that has finished its blocks "
      "of a step's contact or particle pass taking the other thread's last blocks (work stealing, one "
      "compare-and-swap per block; bitwise the same load curve): the disc's loading on the packing cache "
      "took 14.4-14.5 s against 14.1 s, back to back in the slow state (round trip 362-394 ns), because a "
      "stolen block's contact and particle data then cross the cores twice. Measured before it: the two "
      "threads' work in the contact pass differs by 0.78 s per disc and in the particle pass by 0.40 s, "
      "whoever is slower, and the passes' fork and join cost 0.46 s; 1.2 s of the 14.0 s are serial.")
    w("- Not run by this script: Table 3 cases 1, 4, 5 (case files `cases/brazilian/table3_case*.toml`) and the full "
      "convergence study (`cases/brazilian/convergence_basic.toml`).\n")
    w("## 6. Tunnel excavation (issue 6)\n")
    w("Resolution study, damage orientations and the default case's cost: `docs/tunnel_validation.md` "
      "(hand-written; not produced by this script).\n")
    with open(md, "w") as f:
        f.write("\n".join(L) + "\n")
    print(md)


if __name__ == "__main__":
    sys.exit(main())
