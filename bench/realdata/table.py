#!/usr/bin/env python3
"""Tables of the real-data bench (bench/realdata/run.sh): reads OUT/runs/<dataset>/<scenario>/
{eval.json, degrade.json, section} and writes OUT/results.csv (one row per dataset, scenario and
tool), OUT/results.md (clean, tuning-seed and held-back-seed sections) and OUT/realdata.png
(gnuplot: P_V and P_F per tool). Every figure comes from ldrn_eval's JSON; nothing is recomputed
except means, sums and maxima over seeds."""
import argparse
import csv
import json
import os
import subprocess
import sys
from collections import defaultdict

TOOLS_DUAL = ["ldrn_default", "ldrn_paper", "ldrn_rtklib_cfg", "ldrn_persist", "ldrn_rtklib_cfg_persist", "ldrn_confirmed",
              "rnx2rtkp_instantaneous", "rnx2rtkp_continuous", "rnx2rtkp_fix-and-hold"]
TOOLS_L1 = ["ldrn_default_L1", "ldrn_rtklib_cfg_L1", "ldrn_persist_L1", "ldrn_rtklib_cfg_persist_L1", "ldrn_confirmed_L1",
            "rnx2rtkp_instantaneous_L1", "rnx2rtkp_continuous_L1", "rnx2rtkp_fix-and-hold_L1"]
TOOLS = TOOLS_DUAL + TOOLS_L1
FIELDS = ["dataset", "scenario", "section", "tool", "epochs", "P_V", "P_F", "fixed", "wrong_fixes",
          "d95_3d_m", "d95_h_m", "wrong_fix_run_max_s", "gap_max_s", "sats_above_15_in", "sats_above_15_out",
          "epochs_written", "outage_epochs", "slips_inserted", "reacquisitions"]


def load(out):
    rows = []
    runs = os.path.join(out, "runs")
    for ds in sorted(os.listdir(runs)):
        for sc in sorted(os.listdir(os.path.join(runs, ds))):
            w = os.path.join(runs, ds, sc)
            ev = os.path.join(w, "eval.json")
            if not os.path.exists(ev):
                print(f"table.py: {ev} missing (see {w}/*.log)", file=sys.stderr)
                continue
            section = open(os.path.join(w, "section")).read().strip()
            deg = {}
            if os.path.exists(os.path.join(w, "degrade.json")):
                deg = json.load(open(os.path.join(w, "degrade.json")))
            for e in json.load(open(ev)):
                rows.append({
                    "dataset": ds, "scenario": sc, "section": section, "tool": e["label"],
                    "epochs": e["epochs"], "P_V": e["P_V"], "P_F": e["P_F"], "fixed": e["fixed"],
                    "wrong_fixes": e["failures"], "d95_3d_m": e.get("d95_3d_m"), "d95_h_m": e.get("d95_h_m"),
                    "wrong_fix_run_max_s": e.get("wrong_fix_run_max_s", 0.0), "gap_max_s": e.get("gap_max_s"),
                    "sats_above_15_in": deg.get("mean_sats_above_in"),
                    "sats_above_15_out": deg.get("mean_sats_above_out"),
                    "epochs_written": deg.get("epochs_out"), "outage_epochs": deg.get("epochs_in_outage"),
                    "slips_inserted": deg.get("slips_inserted"), "reacquisitions": deg.get("reacquisitions"),
                })
    return rows


def pct(x):
    return f"{100 * x:.1f}"


def mm(x):
    return "–" if x is None or x == 0 else (f"{1000 * x:.1f} mm" if x < 1 else f"{x:.2f} m")


def clean_table(rows):
    lines = ["| dataset | tool | P_V % | wrong fixes (P_F %) | d95 3D | longest wrong-fix run |",
             "|---|---|---|---|---|---|"]
    order = {t: i for i, t in enumerate(TOOLS)}
    for r in sorted(rows, key=lambda r: (r["dataset"], order.get(r["tool"], len(order)))):
        if r["scenario"] != "clean":
            continue
        lines.append(f"| {r['dataset']} | {r['tool']} | {pct(r['P_V'])} | {r['wrong_fixes']} ({pct(r['P_F'])}) | "
                     f"{mm(r['d95_3d_m'])} | {r['wrong_fix_run_max_s']:.0f} s |")
    return lines


def rewrite_check(rows):
    clean = {(r["dataset"], r["tool"]): r for r in rows if r["scenario"] == "clean"}
    diffs = []
    n = 0
    for r in rows:
        if r["scenario"] != "rewrite":
            continue
        n += 1
        c = clean.get((r["dataset"], r["tool"]))
        if c is None:
            continue
        if (c["fixed"], c["wrong_fixes"]) != (r["fixed"], r["wrong_fixes"]) or \
                abs((c["d95_3d_m"] or 0) - (r["d95_3d_m"] or 0)) > 2e-4:
            diffs.append(f"{r['dataset']} {r['tool']}: fixed {c['fixed']} -> {r['fixed']}, wrong "
                         f"{c['wrong_fixes']} -> {r['wrong_fixes']}, d95 {mm(c['d95_3d_m'])} -> {mm(r['d95_3d_m'])}")
    if n == 0:
        return []
    head = (f"Rewrite check (the filter with blockage, outages and slips off, {n} runs): "
            + ("every tool scores as on the original files (fixed epochs, wrong fixes, d95 within 0.2 mm)."
               if not diffs else "differences from the original files:"))
    return [head] + [f"- {d}" for d in diffs]


def blockage_tables(rows, section):
    sel = [r for r in rows if r["section"] == section]
    if not sel:
        return []
    by = defaultdict(list)
    for r in sel:
        by[(r["dataset"], r["tool"])].append(r)
    datasets = sorted({r["dataset"] for r in sel})
    seeds = sorted({r["scenario"] for r in sel}, key=int)
    lines = ["| dataset | sats ≥15° (of) | tool | P_V % mean (min–max) | wrong fixes / epochs | worst d95 3D | "
             "longest wrong-fix run |", "|---|---|---|---|---|---|---|"]
    for ds in datasets:
        first = True
        for tool in TOOLS:
            rs = by.get((ds, tool))
            if not rs:
                continue
            pv = [r["P_V"] for r in rs]
            wrong = sum(r["wrong_fixes"] for r in rs)
            ep = sum(r["epochs"] for r in rs)
            d95 = max((r["d95_3d_m"] or 0) for r in rs)
            run = max(r["wrong_fix_run_max_s"] for r in rs)
            sats = ""
            if first:
                si = sum(r["sats_above_15_in"] or 0 for r in rs) / len(rs)
                so = sum(r["sats_above_15_out"] or 0 for r in rs) / len(rs)
                sats = f"{so:.1f} ({si:.1f})"
            lines.append(f"| {ds if first else ''} | {sats} | {tool} | {pct(sum(pv) / len(pv))} "
                         f"({pct(min(pv))}–{pct(max(pv))}) | {wrong} / {ep} | {mm(d95)} | {run:.0f} s |")
            first = False
    idx = {(r["dataset"], r["scenario"], r["tool"]): r for r in sel}
    for name, group in (("dual-frequency", TOOLS_DUAL), ("single-frequency (L1)", TOOLS_L1)):
        tools = [t for t in group if any((ds, t) in by for ds in datasets)]
        if not tools:
            continue
        lines += ["", f"Per seed, {name}: P_V % (wrong fixes) — seeds {' '.join(seeds)}", ""]
        lines.append("| dataset | seed | " + " | ".join(tools) + " |")
        lines.append("|---|---|" + "---|" * len(tools))
        for ds in datasets:
            for s in seeds:
                cells = []
                for t in tools:
                    r = idx.get((ds, s, t))
                    cells.append("" if r is None else f"{pct(r['P_V'])} ({r['wrong_fixes']})")
                lines.append(f"| {ds} | {s} | " + " | ".join(cells) + " |")
    return lines


def plot(out, rows):
    try:
        subprocess.run(["gnuplot", "--version"], check=True, capture_output=True)
    except (OSError, subprocess.CalledProcessError):
        print("table.py: gnuplot not found: no PNG", file=sys.stderr)
        return
    groups = []  # (label, rows)
    datasets = sorted({r["dataset"] for r in rows})
    for ds in datasets:
        for sec, name in (("clean", "clean"), ("tuning", "canyon"), ("held_back", "held-back")):
            rs = [r for r in rows if r["dataset"] == ds and r["section"] == sec and r["scenario"] != "rewrite"]
            if rs:
                short = {"rtklib_gsi_2005092": "gsi"}.get(ds, ds.split("_")[0])
                groups.append((f"{short} {name}", rs))
    panels = []  # (dat file, number of tools, max P_F, title)
    for name, group in (("dual", TOOLS_DUAL), ("L1", TOOLS_L1)):
        tools = [t for t in group if any(r["tool"] == t for r in rows)]
        if not tools:
            continue
        dat = os.path.join(out, f"realdata_{name}.dat")
        pf_max = 0.0
        with open(dat, "w") as f:
            f.write("group " + " ".join(tools) + " " + " ".join(tools) + "\n")
            for label, rs in groups:
                pv, pf = [], []
                for t in tools:
                    tr = [r for r in rs if r["tool"] == t]
                    pv.append(100 * sum(r["P_V"] for r in tr) / len(tr) if tr else 0)
                    ep = sum(r["epochs"] for r in tr)
                    pf.append(100 * sum(r["wrong_fixes"] for r in tr) / ep if ep else 0)
                pf_max = max([pf_max] + pf)
                f.write('"' + label + '" ' + " ".join(f"{x:.2f}" for x in pv) + " " +
                        " ".join(f"{x:.3f}" for x in pf) + "\n")
        panels.append((dat, len(tools), pf_max, "dual-frequency" if name == "dual" else "single-frequency (L1)"))
    gp = f"""set terminal pngcairo size 1600,{450 * len(panels) * 2} font ",10"
set output "{os.path.join(out, 'realdata.png')}"
set termoption noenhanced
set multiplot layout {2 * len(panels)},1 title "real-data bench: ldrn_rover vs rnx2rtkp (means over seeds under canyon blockage)"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set boxwidth 0.9
set key outside right top
set grid ytics
set xtics rotate by -20
"""
    for dat, n, pf_max, title in panels:
        gp += f"""set title "{title}"
set ylabel "P_V: fixed within 0.30 m, %"
set yrange [0:105]
plot for [i=2:{n + 1}] "{dat}" using i:xtic(1) title columnhead(i)
set ylabel "P_F: fixed > 0.30 m off, %"
set yrange [0:{max(1.0, 1.2 * pf_max):.3f}]
plot for [i={n + 2}:{2 * n + 1}] "{dat}" using i:xtic(1) title columnhead(i)
"""
    gp += "unset multiplot\n"
    subprocess.run(["gnuplot"], input=gp.encode(), check=False)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--runtime-s", type=int, default=None)
    ap.add_argument("--seeds", default="")
    ap.add_argument("--held-back-seeds", default="")
    a = ap.parse_args()
    rows = load(a.out)
    with open(os.path.join(a.out, "results.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    try:
        commit = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True).stdout.strip()
    except OSError:
        commit = "?"
    md = ["# Real-data bench", "",
          f"`bench/realdata/run.sh` at commit {commit}; tuning seeds: {a.seeds or '-'}; held-back seeds: "
          f"{a.held_back_seeds or 'not run'}" + (f"; wall time {a.runtime_s} s." if a.runtime_s is not None else "."),
          "Scored by ldrn_eval against the static truth over the original rover file's epochs: P_V = fixed "
          "within 0.30 m, wrong fix = fixed and > 0.30 m off, d95 over fixed epochs.", "",
          "## Clean (original files, kinematic)", ""] + clean_table(rows) + [""] + rewrite_check(rows) + [""]
    t = blockage_tables(rows, "tuning")
    if t:
        md += ["## Street-canyon blockage + outages + cycle slips: tuning seeds", "",
               "`sats ≥15°`: satellites with an ephemeris above 15° per epoch after (before) the degradation, "
               "mean over seeds and epochs.", ""] + t + [""]
    h = blockage_tables(rows, "held_back")
    if h:
        md += ["## Held-back seeds (never used for tuning)", ""] + h + [""]
    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write("\n".join(md))
    plot(a.out, rows)
    print("\n".join(md))


if __name__ == "__main__":
    main()
