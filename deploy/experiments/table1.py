#!/usr/bin/env python3
"""The paper's Table 1 (performance degradation analysis) on a simulated scenario.

    deploy/experiment.sh table1 SCENARIO --out DIR [--length short|full] [--seed N]
                                         [--profile default|paper] [--rows 1,2,...]

Every row is one setting of the receiver or the engine against the baseline (row 1):

  receiver rows (2-5): the observation-level simulator's rover receiver (ldrn_sim run
      --rover-wipeoff/--rover-carrier/--rover-l2c): its behaviour drawn from the calibration of
      the IF receiver run with those switches (sim/data/receiver_calibration.toml, rows keyed by
      wipeoff, carrier, l2c; deploy/experiments/calibrate_receiver.sh measures them). Same drive,
      sky, stations and station noise as the baseline; only the rover receiver differs.
  age-of-data rows (6-9): post-processed with the base delayed by the age (ldrn_rover rtk
      --added-age-s): rover epoch t gets the newest master epoch at or before t - age. That is
      what the live rover does with the server's added age (`experiment.sh age-of-data` over DDS
      measured p50 age = the setting within 1 ms, README "The network"); post-processing makes it
      deterministic and cheap enough for a golden CI run.
  engine rows (10-15): the baseline's observations, one engine switch (rover/rtk/options.hpp):
      base = the alternate station (15 km), use_sbas_l1 / use_gps_l2c / use_galileo_e1 = false,
      exclusion_depth = 0, antenna_calibration = false.

The baseline: rover receiver with data wipeoff (LNAV predicted, SBAS observed), hybrid vector
tracking with the adaptive B_theta, L2C CM+CL; the engine of --profile (default: default, our
engine; paper: the paper's engine, rover/config/rtk_profiles.hpp) against the master station, the rover antenna
calibrated from a static session (deploy/experiments/calibrate_pcv.sh). Scored by ldrn_eval
(P_V, P_S, P_F with the 30 cm threshold; P_F_integer by the simulator's true integers).

Writes DIR/table1.csv, DIR/table1.md (ours beside the paper's, the sign of dP_F against the
baseline per row, the 5x check of row 2), DIR/table1.png (gnuplot), and per row DIR/rows/NN/
(.pos, eval.json, the command lines). Only the standard library and gnuplot.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))

# The baseline receiver (Table 1 row 1) and each row's departure from it.
BASE_RX = {"wipeoff": "data", "carrier": "vector_adaptive", "l2c": "cm_cl"}

# id, description, receiver changes, engine --set list, base station role, added age (s),
# paper P_V, P_S, P_F (%), whether the paper's dP_F sign is checked (rows 2, 4, 8-11, 15: Show 3).
ROWS = [
    (1, "Baseline system", {}, [], "master", 0.0, 87.2, 84.8, 2.4, False),
    (2, "LNAV & SBAS data bit prediction disabled", {"wipeoff": "none"}, [], "master", 0.0, 79.4, 54.4, 25.0, True),
    (3, "Scalar tracking with adaptive B_theta", {"carrier": "scalar_adaptive"}, [], "master", 0.0, 87.1, 84.1, 3.0, False),
    (4, "Scalar tracking with fixed B_theta", {"carrier": "scalar_fixed"}, [], "master", 0.0, 86.9, 80.7, 6.2, True),
    (5, "GPS L2CL tracking", {"l2c": "cl"}, [], "master", 0.0, 83.2, 80.8, 2.3, False),
    (6, "Age of data = 200 ms", {}, [], "master", 0.2, 87.4, 85.0, 2.4, False),
    (7, "Age of data = 400 ms", {}, [], "master", 0.4, 87.3, 83.8, 3.5, False),
    (8, "Age of data = 600 ms", {}, [], "master", 0.6, 87.2, 82.1, 5.1, True),
    (9, "Age of data = 1000 ms", {}, [], "master", 1.0, 87.0, 82.0, 5.0, True),
    (10, "15 km baseline", {}, [], "alternate", 0.0, 86.6, 78.9, 7.7, True),
    (11, "Sans SBAS", {}, ["use_sbas_l1=false"], "master", 0.0, 78.6, 73.1, 5.5, True),
    (12, "Sans GPS L2C (L+M)", {}, ["use_gps_l2c=false"], "master", 0.0, 83.6, 82.5, 1.1, False),
    (13, "Sans Galileo E1 (B+C)", {}, ["use_galileo_e1=false"], "master", 0.0, 77.4, 75.9, 1.4, False),
    (14, "No scored exclusion", {}, ["exclusion_depth=0"], "master", 0.0, 78.8, 75.6, 3.2, False),
    (15, "No antenna calibration", {}, ["antenna_calibration=false"], "master", 0.0, 87.0, 82.8, 4.2, True),
]

COLUMNS = ["scenario", "description", "P_V", "P_S", "P_F", "P_F_integer", "d95_3d_m", "d95_h_m",
           "paper_P_V", "paper_P_S", "paper_P_F", "dP_F", "paper_dP_F", "sign_checked", "sign_ok",
           "epochs", "fixed", "setting"]


def die(msg):
    print(f"experiment.sh table1: {msg}", file=sys.stderr)
    sys.exit(2)


def run(cmd, log, cwd=None):
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=cwd)
    if r.returncode != 0:
        with open(log) as f:
            sys.stderr.write(f.read()[-3000:])
        die(f"failed ({r.returncode}): {' '.join(cmd)} (log {log})")


def rx_key(rx):
    return f"{rx['wipeoff']}_{rx['carrier']}_{rx['l2c']}"


def manifest(sim):
    m = json.load(open(os.path.join(sim, "manifest.json")))
    files = m["files"]
    first = lambda kind: os.path.join(sim, [f["path"] for f in files if f["kind"] == kind][0])
    station = lambda role: os.path.join(sim, [f["path"] for f in files
                                              if f["kind"] == "station_obs" and f.get("role") == role][0])
    station_id = lambda role: [f["id"] for f in files if f["kind"] == "station_obs" and f.get("role") == role][0]
    return {"truth": first("truth"), "rover": first("rover_obs"), "nav": first("nav"),
            "amb": first("ambiguities"), "master": station("master"), "alternate": station("alternate"),
            "master_id": station_id("master"), "alternate_id": station_id("alternate")}


def pct(x):
    return None if x is None else 100.0 * x


def f1(x):
    return "" if x is None else f"{x:.1f}"


def f2(x):
    return "" if x is None else f"{x:.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario")
    ap.add_argument("--out", required=True)
    ap.add_argument("--length", default="short", choices=["short", "full"])
    ap.add_argument("--seed", type=int)
    ap.add_argument("--profile", default="default", choices=["default", "paper"])
    ap.add_argument("--rows", default="", help="comma-separated row ids (default: all 15)")
    ap.add_argument("--bin", default=os.environ.get("LDRN_BIN", os.path.join(REPO, "build", "bin")))
    ap.add_argument("--keep", action="store_true", help="keep the simulator outputs (default: deleted at the end)")
    ap.add_argument("--reuse", action="store_true",
                    help="reuse DIR's simulator runs and rover antenna table where complete (a run cut short)")
    a = ap.parse_args()
    bin_ = os.path.abspath(a.bin)
    for b in ("ldrn_sim", "ldrn_rover", "ldrn_eval"):
        if not os.access(os.path.join(bin_, b), os.X_OK):
            die(f"{bin_}/{b} not built (set LDRN_BIN)")
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    log = os.path.join(out, "table1.log")
    open(log, "w").close()
    want = {int(x) for x in a.rows.split(",") if x} if a.rows else {r[0] for r in ROWS}
    if 1 not in want:
        want.add(1)  # every dP_F is against the baseline
    rows = [r for r in ROWS if r[0] in want]
    seed = ["--seed", str(a.seed)] if a.seed is not None else []
    t0 = time.time()

    # 1. The rover antenna, calibrated from the scenario's static session (as the paper did).
    pcv_dir = os.path.join(out, "pcv")
    pcv = os.path.join(pcv_dir, "rover_pcv_calibrated.csv")
    env = dict(os.environ, LDRN_BIN=bin_)
    if not (a.reuse and os.path.exists(pcv)):
        with open(log, "a") as f:
            f.write(f"$ calibrate_pcv.sh {a.scenario} --length {a.length} --out {pcv_dir}\n")
            f.flush()
            r = subprocess.run([os.path.join(HERE, "calibrate_pcv.sh"), a.scenario, "--length", a.length,
                                "--out", pcv_dir], stdout=f, stderr=subprocess.STDOUT, env=env)
        if r.returncode != 0:
            die(f"calibrate_pcv.sh failed (log {log})")

    # 2. One simulator run per rover receiver (same seed: same drive, sky, stations).
    sims = {}
    for r_ in rows:
        rx = dict(BASE_RX, **r_[2])
        k = rx_key(rx)
        if k in sims:
            continue
        sim = os.path.join(out, "sim", k)
        if a.reuse and os.path.exists(os.path.join(sim, "manifest.json")):
            sims[k] = manifest(sim)
            continue
        run([os.path.join(bin_, "ldrn_sim"), "run", a.scenario, "--length", a.length, *seed, "--out", sim,
             "--rover-wipeoff", rx["wipeoff"], "--rover-carrier", rx["carrier"], "--rover-l2c", rx["l2c"]], log)
        sims[k] = manifest(sim)

    # 3. The engine on each row.
    results = []
    for (rid, desc, rxd, sets, role, age_s, pv, ps, pf, checked) in rows:
        rx = dict(BASE_RX, **rxd)
        m = sims[rx_key(rx)]
        d = os.path.join(out, "rows", f"{rid:02d}")
        os.makedirs(d, exist_ok=True)
        pos = os.path.join(d, "rover.pos")
        cmd = [os.path.join(bin_, "ldrn_rover"), "rtk", "--quiet", "--no-progress", "--profile", a.profile,
               "--rover", m["rover"], "--base", m[role], "--nav", m["nav"], "--set", f"rover_pcv_file={pcv}",
               "--out", pos]
        for s in sets:
            cmd += ["--set", s]
        if age_s > 0:
            cmd += ["--added-age-s", f"{age_s:g}"]
        ev = os.path.join(d, "eval.json")
        cmd_file = os.path.join(d, "command.txt")
        done = (a.reuse and os.path.exists(ev) and os.path.exists(cmd_file)
                and open(cmd_file).read() == " ".join(cmd) + "\n")
        if not done:  # the engine, then the scorer; the command is kept so --reuse knows the row is done
            run(cmd, log)
            run([os.path.join(bin_, "ldrn_eval"), "--truth", m["truth"], "--schedule", m["rover"], "--solution", pos,
                 "--label", f"row{rid}", "--true-ambiguities", m["amb"], "--ambiguity-base", m[f"{role}_id"],
                 "--fixed-integers", pos + ".fixed_dd.csv", "--json", ev], log)
            with open(cmd_file, "w") as f:
                f.write(" ".join(cmd) + "\n")
        e = json.load(open(ev))
        e = e[0] if isinstance(e, list) else e
        setting = ", ".join([f"receiver {rx['wipeoff']}/{rx['carrier']}/{rx['l2c']}"] + sets +
                            ([f"base {m[f'{role}_id']}"] if role != "master" else []) +
                            ([f"added age {age_s * 1000:.0f} ms"] if age_s > 0 else []))
        results.append({"scenario": rid, "description": desc, "P_V": pct(e["P_V"]), "P_S": pct(e["P_S"]),
                        "P_F": pct(e["P_F"]), "P_F_integer": pct(e.get("P_F_integer")),
                        "d95_3d_m": e.get("d95_3d_m"), "d95_h_m": e.get("d95_h_m"),
                        "paper_P_V": pv, "paper_P_S": ps, "paper_P_F": pf, "checked": checked,
                        "epochs": e["epochs"], "fixed": e["fixed"], "setting": setting})
        print(f"experiment.sh table1: row {rid:2d} {desc}: P_V {f1(pct(e['P_V']))} P_S {f1(pct(e['P_S']))} "
              f"P_F {f2(pct(e['P_F']))} % ({setting})", flush=True)

    write_outputs(out, a, results, time.time() - t0)
    if not a.keep:
        shutil.rmtree(os.path.join(out, "sim"), ignore_errors=True)
        shutil.rmtree(os.path.join(pcv_dir, "static"), ignore_errors=True)


def write_outputs(out, a, results, wall_s):
    base = next(r for r in results if r["scenario"] == 1)
    for r in results:
        r["dP_F"] = r["P_F"] - base["P_F"]
        r["paper_dP_F"] = r["paper_P_F"] - base["paper_P_F"]
        # the paper's sign: every checked row has paper dP_F > 0, so ours must be > 0 too
        r["sign_ok"] = (r["dP_F"] > 0) == (r["paper_dP_F"] > 0) if r["scenario"] != 1 else None
    with open(os.path.join(out, "table1.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in results:
            w.writerow([r["scenario"], r["description"], f2(r["P_V"]), f2(r["P_S"]), f2(r["P_F"]), f2(r["P_F_integer"]),
                        "" if r["d95_3d_m"] is None else f"{r['d95_3d_m']:.4f}",
                        "" if r["d95_h_m"] is None else f"{r['d95_h_m']:.4f}",
                        f1(r["paper_P_V"]), f1(r["paper_P_S"]), f1(r["paper_P_F"]), f2(r["dP_F"]), f1(r["paper_dP_F"]),
                        int(r["checked"]), "" if r["sign_ok"] is None else int(r["sign_ok"]),
                        r["epochs"], r["fixed"], r["setting"]])
    checked = [r for r in results if r["checked"]]
    ok = [r for r in checked if r["sign_ok"]]
    r2 = next((r for r in results if r["scenario"] == 2), None)
    lines = [f"# Table 1 on {a.scenario} ({a.length}, seed {a.seed if a.seed is not None else 'scenario default'}, "
             f"engine profile {a.profile})", "",
             "Ours beside the paper's (deep-urban-unaided-cdgnss.tex, Table 1). P_V, P_S, P_F in % of epochs "
             "(ldrn_eval, 30 cm); P_F_int: wrong fixes by the simulator's true integers; dP_F against row 1. "
             "Sign: our dP_F has the paper's sign (checked rows: 2, 4, 8-11, 15).", "",
             "| # | scenario | P_V | P_S | P_F | P_F_int | d95 3D cm | paper P_V | paper P_S | paper P_F | dP_F | paper dP_F | sign |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        sign = "" if r["sign_ok"] is None else ("ok" if r["sign_ok"] else "**differs**")
        if not r["checked"] and r["sign_ok"] is not None:
            sign = f"({sign.strip('*')})"
        d95 = "" if r["d95_3d_m"] is None else f"{100 * r['d95_3d_m']:.1f}"
        lines.append(f"| {r['scenario']} | {r['description']} | {f1(r['P_V'])} | {f1(r['P_S'])} | {f2(r['P_F'])} | "
                     f"{f2(r['P_F_integer'])} | {d95} | {f1(r['paper_P_V'])} | {f1(r['paper_P_S'])} | "
                     f"{f1(r['paper_P_F'])} | {'+' if r['dP_F'] > 0 else ''}{f2(r['dP_F'])} | "
                     f"{'+' if r['paper_dP_F'] > 0 else ''}{f1(r['paper_dP_F'])} | {sign} |")
    lines += ["", f"Checked rows with the paper's sign of dP_F: {len(ok)} of {len(checked)} "
              f"({', '.join(str(r['scenario']) for r in checked if not r['sign_ok']) or 'none'} differ)."]
    if r2 is not None:
        ratio = r2["P_F"] / base["P_F"] if base["P_F"] > 0 else None
        lines.append(f"Bit prediction off: P_F {f2(base['P_F'])} -> {f2(r2['P_F'])} % "
                     f"({'x' + format(ratio, '.1f') if ratio is not None else 'baseline 0'}; the paper x10.4; "
                     f"Show 3 asks >= x5: {'met' if ratio is not None and ratio >= 5 else 'not met'}).")
    lines += ["", "Settings (receiver wipeoff/carrier/l2c; engine --set; base; added age):", ""]
    lines += [f"- {r['scenario']}: {r['setting']}" for r in results]
    lines += ["", f"{len(results)} rows, {results[0]['epochs']} epochs each, {wall_s:.0f} s wall."]
    with open(os.path.join(out, "table1.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    plot(out, a, results)


def plot(out, a, results):
    if not shutil.which("gnuplot"):
        print("experiment.sh table1: gnuplot not found: no PNG", file=sys.stderr)
        return
    dat = os.path.join(out, "table1.dat")
    with open(dat, "w") as f:
        f.write("# row P_V P_S P_F paper_P_V paper_P_S paper_P_F\n")
        for r in results:
            f.write(f"{r['scenario']} {r['P_V']:.3f} {r['P_S']:.3f} {r['P_F']:.3f} "
                    f"{r['paper_P_V']} {r['paper_P_S']} {r['paper_P_F']}\n")
    title = f"{a.scenario} ({a.length}, profile {a.profile}): Table 1, ours vs the paper"
    subprocess.run(["gnuplot", "-e", f"data='{dat}'; out='{os.path.join(out, 'table1.png')}'; ttl='{title}'",
                    os.path.join(HERE, "table1.gp")], check=False)


if __name__ == "__main__":
    main()
