#!/usr/bin/env python3
"""Tables and plots of deploy/experiment.sh.

Reads runs.tsv (one network run per setting), the scenario manifest, each run's ldrn_eval JSON and
the rover's per-epoch age-of-data CSV (rover.pos.age.csv), writes results.csv, results.md and the
gnuplot PNGs (deploy/experiments/*.gp). Only the standard library and the gnuplot binary.
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
AGE_TOLERANCE_MS = 20.0

COLUMNS = ["setting", "age_of_data_ms", "measured_age_ms_p50", "measured_age_ms_p95", "age_ok",
           "station", "role", "baseline_km", "start_km", "P_V", "P_S", "P_F", "P_U",
           "d95_3d_m", "d95_h_m", "d95_v_m", "float_d95_3d_m", "epochs", "epochs_with_base", "fixed", "wall_s", "rc"]


def nearest_rank(values, q):
    """Nearest-rank percentile (the convention of ldrn_eval); None for no values."""
    if not values:
        return None
    v = sorted(values)
    k = max(1, math.ceil(q / 100.0 * len(v)))
    return v[k - 1]


def read_ages_ms(path):
    """Age of data (ms) of every epoch that used a base epoch, and the epoch count."""
    ages, epochs = [], 0
    if not os.path.exists(path):
        return ages, epochs
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            epochs += 1
            if row.get("age_s"):
                ages.append(float(row["age_s"]) * 1000.0)
    return ages, epochs


def truth_start_ecef(path):
    with open(path, newline="") as f:
        row = next(csv.DictReader(f))
    return [float(row["x_ecef_m"]), float(row["y_ecef_m"]), float(row["z_ecef_m"])]


def fmt(v, spec):
    if v is None:
        return ""
    out = format(v, spec)
    return out[1:] if out.startswith("-") and float(out) == 0.0 else out  # no "-0"


def pct(v):
    return "" if v is None else f"{100.0 * v:.2f}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mode", required=True, choices=["age-of-data", "baseline"])
    ap.add_argument("--runs", required=True)
    ap.add_argument("--sim", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--scenario", default="")
    ap.add_argument("--speed", default="")
    a = ap.parse_args()

    m = json.load(open(os.path.join(a.sim, "manifest.json")))
    files = {f["kind"]: f for f in m["files"] if f["kind"] != "station_obs"}
    st_files = {f["id"]: f for f in m["files"] if f["kind"] == "station_obs"}
    st_pos = {s["id"]: s for s in m.get("stations", [])}
    start = truth_start_ecef(os.path.join(a.sim, files["truth"]["path"]))

    rows = []
    with open(a.runs, newline="") as f:
        for r in csv.DictReader(f, delimiter="\t"):
            st = r["station"]
            ev = {}
            ej = os.path.join(r["rundir"], "eval.json")
            if os.path.exists(ej):
                ev = json.load(open(ej))[0]
            ages, epochs = read_ages_ms(os.path.join(r["rundir"], "rover.pos.age.csv"))
            p50 = nearest_rank(ages, 50)
            setting_ms = float(r["age_of_data_ms"])
            sf = st_files.get(st, {})
            dmax = sf.get("max_distance_to_route_m", st_pos.get(st, {}).get("max_distance_to_route_m"))
            e = st_pos.get(st, {}).get("ecef_m")
            rows.append({
                "setting": r["setting"],
                "age_of_data_ms": int(setting_ms),
                "measured_age_ms_p50": p50,
                "measured_age_ms_p95": nearest_rank(ages, 95),
                "age_ok": None if p50 is None else abs(p50 - setting_ms) <= AGE_TOLERANCE_MS,
                "station": st,
                "role": sf.get("role", ""),
                "baseline_km": None if dmax is None else dmax / 1000.0,
                "start_km": None if e is None else math.dist(e, start) / 1000.0,
                "P_V": ev.get("P_V"), "P_S": ev.get("P_S"), "P_F": ev.get("P_F"), "P_U": ev.get("P_U"),
                "d95_3d_m": ev.get("d95_3d_m"), "d95_h_m": ev.get("d95_h_m"), "d95_v_m": ev.get("d95_v_m"),
                "float_d95_3d_m": ev.get("float_d95_3d_m"),
                "epochs": epochs, "epochs_with_base": len(ages), "fixed": ev.get("fixed"),
                "wall_s": float(r["wall_s"]), "rc": int(r["rc"]),
            })

    with open(os.path.join(a.out, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            out = []
            for c in COLUMNS:
                v = r[c]
                if v is None:
                    out.append("")
                elif isinstance(v, bool):
                    out.append("yes" if v else "no")
                elif isinstance(v, float):
                    out.append("0" if v == 0 else f"{v:.6g}")
                else:
                    out.append(str(v))
            w.writerow(out)

    title = {"age-of-data": "Age of data (server-added delay), rover on the master station",
             "baseline": "Baseline: rover's station request, age of data 0"}[a.mode]
    md = [f"# {title}", "",
          f"Scenario `{a.scenario}` ({m.get('length', '')}, seed {m.get('seed', '')}, {m.get('epochs', '')} epochs "
          f"at {m.get('obs_rate_hz', '')} Hz), network over Cyclone DDS on loopback, replay speed {a.speed}x. "
          "P_V/P_S/P_F in % of the schedule epochs (ldrn_eval; results.csv holds fractions); "
          "measured age = nearest-rank percentile of the rover's per-epoch age of data (rover.pos.age.csv); "
          f"age ok = |p50 - setting| <= {AGE_TOLERANCE_MS:.0f} ms; baseline = the station's largest distance to "
          "the route (manifest), start = distance to the rover's first truth position.", "",
          "| setting | age set (ms) | age p50 (ms) | age p95 (ms) | age ok | station | baseline (km) | start (km) "
          "| P_V % | P_S % | P_F % | d95 3D (m) | float d95 3D (m) | epochs with base | wall (s) |",
          "|---|---:|---:|---:|:-:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        ok = "" if r["age_ok"] is None else ("yes" if r["age_ok"] else "**no**")
        md.append(f"| {r['setting']} | {r['age_of_data_ms']} | {fmt(r['measured_age_ms_p50'], '.0f')} | "
                  f"{fmt(r['measured_age_ms_p95'], '.0f')} | {ok} | {r['station']} ({r['role']}) | "
                  f"{fmt(r['baseline_km'], '.1f')} | {fmt(r['start_km'], '.1f')} | {pct(r['P_V'])} | {pct(r['P_S'])} | "
                  f"{pct(r['P_F'])} | {fmt(r['d95_3d_m'], '.3f')} | {fmt(r['float_d95_3d_m'], '.3f')} | {r['epochs_with_base']}/{r['epochs']} | "
                  f"{r['wall_s']:.1f} |")
    bad = [r["setting"] for r in rows if r["rc"] != 0]
    if bad:
        md += ["", f"network.sh failed or timed out for: {', '.join(bad)} (see runs/*/network.log)."]

    # Plots (gnuplot): data file + the script of deploy/experiments.
    dat = os.path.join(a.out, "results.dat")
    with open(dat, "w") as f:
        f.write("# label age_set_ms age_p50_ms P_V_pct P_F_pct baseline_km P_V_text\n")
        for r in rows:
            if r["P_V"] is None:
                continue
            label = f"{r['station']} ({fmt(r['baseline_km'], '.1f')} km)"
            f.write(f"\"{label}\" {r['age_of_data_ms']} {fmt(r['measured_age_ms_p50'], '.1f') or 'NaN'} "
                    f"{100 * r['P_V']:.3f} {100 * r['P_F']:.3f} {fmt(r['baseline_km'], '.3f') or 'NaN'} "
                    f"\"{100 * r['P_V']:.1f}\"\n")
    gp = {"age-of-data": ("age_of_data.gp", "age_of_data.png"), "baseline": ("baseline.gp", "baseline_pv.png")}[a.mode]
    png = os.path.join(a.out, gp[1])
    if shutil.which("gnuplot"):
        res = subprocess.run(["gnuplot", "-e", f"data='{dat}'; out='{png}'; scen='{a.scenario}'",
                              os.path.join(HERE, gp[0])], capture_output=True, text=True)
        if res.returncode != 0:
            print(f"summarize.py: gnuplot failed: {res.stderr.strip()}", file=sys.stderr)
        else:
            md += ["", f"![{gp[1]}]({gp[1]})"]
    else:
        print("summarize.py: gnuplot not found: no plots", file=sys.stderr)

    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
