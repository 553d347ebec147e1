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

RTKLIB beside the baseline (issue 10): Debian's rnx2rtkp on exactly the baseline row's rover
RINEX, master RINEX and nav, kinematic, L1+L2, GPS + SBAS + Galileo (pos1-navsys = 11), the
engine's elevation mask, once per ambiguity mode (instantaneous, continuous, fix-and-hold), with
the same calibrated rover antenna table (written as a one-antenna ANTEX file, base antenna none:
the table is relative to the station antenna, as for our engine), scored by the same ldrn_eval
call on the same schedule (same epochs, same 0.30 m rule) -> DIR/rtklib.csv and a section of
DIR/table1.md; DIR/rtklib/ holds the confs, the ANTEX file and the .pos files (rtklib_rows()
below). --no-rtklib leaves it out; without rnx2rtkp on PATH the section says so.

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


def calibrate_pcv(out, a, bin_, log):
    """The rover antenna, calibrated from the scenario's static session (as the paper did)."""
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
    return pcv


def simulate(out, a, bin_, rx, log):
    """One simulator run for rover receiver rx (same seed: same drive, sky, stations)."""
    sim = os.path.join(out, "sim", rx_key(rx))
    if a.reuse and os.path.exists(os.path.join(sim, "manifest.json")):
        return manifest(sim)
    seed = ["--seed", str(a.seed)] if a.seed is not None else []
    run([os.path.join(bin_, "ldrn_sim"), "run", a.scenario, "--length", a.length, *seed, "--out", sim,
         "--rover-wipeoff", rx["wipeoff"], "--rover-carrier", rx["carrier"], "--rover-l2c", rx["l2c"]], log)
    return manifest(sim)


def run_engine(bin_, m, role, profile, pcv, sets, age_s, d, label, log, reuse):
    """`ldrn_rover rtk` on simulator run m against station `role`, then ldrn_eval with the true
    integers; d gets rover.pos, eval.json and command.txt. Returns the eval.json object."""
    os.makedirs(d, exist_ok=True)
    pos = os.path.join(d, "rover.pos")
    cmd = [os.path.join(bin_, "ldrn_rover"), "rtk", "--quiet", "--no-progress", "--profile", profile,
           "--rover", m["rover"], "--base", m[role], "--nav", m["nav"], "--set", f"rover_pcv_file={pcv}",
           "--out", pos]
    for s in sets:
        cmd += ["--set", s]
    if age_s > 0:
        cmd += ["--added-age-s", f"{age_s:g}"]
    ev = os.path.join(d, "eval.json")
    cmd_file = os.path.join(d, "command.txt")
    done = (reuse and os.path.exists(ev) and os.path.exists(cmd_file)
            and open(cmd_file).read() == " ".join(cmd) + "\n")
    if not done:  # the engine, then the scorer; the command is kept so --reuse knows the row is done
        run(cmd, log)
        run([os.path.join(bin_, "ldrn_eval"), "--truth", m["truth"], "--schedule", m["rover"], "--solution", pos,
             "--label", label, "--true-ambiguities", m["amb"], "--ambiguity-base", m[f"{role}_id"],
             "--fixed-integers", pos + ".fixed_dd.csv", "--json", ev], log)
        with open(cmd_file, "w") as f:
            f.write(" ".join(cmd) + "\n")
    e = json.load(open(ev))
    return e[0] if isinstance(e, list) else e


def engine_option(bin_, profile, key):
    """One [rtk] option of the engine as `ldrn_rover config --profile P` prints it."""
    r = subprocess.run([os.path.join(bin_, "ldrn_rover"), "config", "--profile", profile],
                       capture_output=True, text=True)
    if r.returncode != 0:
        die(f"ldrn_rover config --profile {profile} failed: {r.stderr.strip()}")
    for line in r.stdout.splitlines():
        k, sep, v = line.partition("=")
        if sep and k.strip() == key:
            return v.split("#")[0].strip().strip('"')
    die(f"ldrn_rover config --profile {profile} prints no {key}")


# --- RTKLIB (Debian's rnx2rtkp) on the baseline row's files ---------------------------------------
# The modes, in the order of the rows R1..R3; the template is the simulator's RTKLIB conf
# (sim/rtklib/kinematic_l12_gesbas.conf: kinematic, forward, L1+L2, navsys 11 = GPS + SBAS +
# Galileo, broadcast ionosphere, Saastamoinen, AR ratio 3), of which the keys below are replaced.
RTKLIB_MODES = [("R1", "instantaneous"), ("R2", "continuous"), ("R3", "fix-and-hold")]
RTKLIB_TEMPLATE = os.path.join(REPO, "sim", "rtklib", "kinematic_l12_gesbas.conf")
RTKLIB_ANTENNA = "LDRNCAL"  # the antenna type the generated ANTEX file calls the calibrated rover table
RTKLIB_COLUMNS = ["row", "mode", "P_V", "P_S", "P_F", "d95_3d_m", "d95_h_m", "epochs", "fixed", "setting"]


def pcv_at(table, el_deg):
    """The table's value at el_deg: linear between rows, the edge row held outside (as
    common/antex/elevation_pcv.hpp's ElevationPcv::at)."""
    els = [r[0] for r in table]
    if el_deg <= els[0]:
        return table[0][1]
    if el_deg >= els[-1]:
        return table[-1][1]
    for i in range(1, len(els)):
        if el_deg <= els[i]:
            t = (el_deg - els[i - 1]) / (els[i] - els[i - 1])
            return table[i - 1][1] + t * (table[i][1] - table[i - 1][1])
    return table[-1][1]


def write_antex(pcv_csv, path):
    """The calibrated rover table (el_deg,l1_m,l2_m; added to the range, as ANTEX) as a one-antenna
    ANTEX 1.4 file: PCO 0, NOAZI every 5 deg of zenith angle 0..90 (the grid rnx2rtkp interpolates
    on), mm. rnx2rtkp takes a receiver antenna's frequency from the digit of G01/G02 (the system
    letter is not read), so L1 serves GPS L1 C/A, Galileo E1 and SBAS L1 as in our engine (band 1)."""
    rows = [l.strip() for l in open(pcv_csv) if l.strip() and not l.startswith("#")]
    head = rows[0].split(",")
    body = [[float(x) for x in r.split(",")] for r in rows[1:]]
    bands = {}
    for j, h in enumerate(head[1:], start=1):
        if not (h.startswith("l") and h.endswith("_m")):
            die(f"{pcv_csv}: unexpected column {h}")
        bands[h[1:-2]] = [(r[0], r[j]) for r in body]
    if not {"1", "2"} <= set(bands):
        die(f"{pcv_csv}: needs l1_m and l2_m")
    rec = lambda text, label: f"{text:<60s}{label}"
    L = [rec("     1.4            M", "ANTEX VERSION / SYST"), rec("A", "PCV TYPE / REFANT"),
         rec(f"rover table {os.path.basename(pcv_csv)}, calibrated", "COMMENT"), rec("", "END OF HEADER"),
         rec("", "START OF ANTENNA"), rec(f"{RTKLIB_ANTENNA:<20s}{'':20s}", "TYPE / SERIAL NO"),
         rec("     0.0", "DAZI"), rec("     0.0  90.0   5.0", "ZEN1 / ZEN2 / DZEN"),
         rec(f"{2:6d}", "# OF FREQUENCIES")]
    for band in ("1", "2"):
        f = f"G0{band}"
        L += [rec(f"   {f}", "START OF FREQUENCY"), rec(f"{0:10.2f}{0:10.2f}{0:10.2f}", "NORTH / EAST / UP"),
              "   NOAZI" + "".join(f"{1e3 * pcv_at(bands[band], 90.0 - z):8.2f}" for z in range(0, 91, 5)),
              rec(f"   {f}", "END OF FREQUENCY")]
    L.append(rec("", "END OF ANTENNA"))
    with open(path, "w") as fh:
        fh.write("\n".join(L) + "\n")


def rtklib_conf(mode, elmask_deg, antex, path):
    """The template with the mode, our elevation mask, the calibrated rover antenna and no base
    antenna (the table is relative to the station antenna), the base at its RINEX header.
    pos1-posopt2 = on: rnx2rtkp applies a receiver antenna's PCV only with it (off: the PCO alone,
    which is 0 here; measured on short seed 7 fix-and-hold: off, the table or its negation give
    the same solution; on, the table P_F 0.33 %, d95v 7.4 cm, its negation 0.82 %, 12.7 cm)."""
    over = {"pos2-armode": mode, "pos1-elmask": f"{elmask_deg:g}", "pos1-posopt2": "on", "ant1-anttype": RTKLIB_ANTENNA,
            "ant2-postype": "rinexhead", "ant2-anttype": "", "file-rcvantfile": antex, "out-solformat": "xyz"}
    seen, lines = set(), []
    for line in open(RTKLIB_TEMPLATE):
        k = line.split("=")[0].strip()
        if k in over and not line.lstrip().startswith("#"):
            lines.append(f"{k:<19s}={over[k]}\n")
            seen.add(k)
        else:
            lines.append(line)
    lines += [f"{k:<19s}={v}\n" for k, v in over.items() if k not in seen]
    with open(path, "w") as fh:
        fh.writelines(lines)


def rtklib_rows(out, bin_, m, role, pcv, elmask_deg, log, reuse):
    """rnx2rtkp in each mode on simulator run m (rover vs station `role`), each scored by ldrn_eval
    on the rover's schedule. Returns the rows, or None when rnx2rtkp is not installed."""
    exe = shutil.which("rnx2rtkp")
    if exe is None:
        return None
    d = os.path.join(out, "rtklib")
    os.makedirs(d, exist_ok=True)
    antex = os.path.join(d, "rover_pcv_calibrated.atx")
    write_antex(pcv, antex)
    rows = []
    for rid, mode in RTKLIB_MODES:
        conf = os.path.join(d, f"kin_{mode}.conf")
        rtklib_conf(mode, elmask_deg, antex, conf)
        pos = os.path.join(d, f"rnx2rtkp_{mode}.pos")
        ev = os.path.join(d, f"eval_{mode}.json")
        cmd = [exe, "-k", conf, "-o", pos, m["rover"], m[role], m["nav"]]
        cmd_file = os.path.join(d, f"command_{mode}.txt")
        done = (reuse and os.path.exists(ev) and os.path.exists(cmd_file)
                and open(cmd_file).read() == " ".join(cmd) + "\n")
        if not done:
            run(cmd, log)
            run([os.path.join(bin_, "ldrn_eval"), "--truth", m["truth"], "--schedule", m["rover"],
                 "--solution", pos, "--label", f"rnx2rtkp_{mode}", "--json", ev], log)
            with open(cmd_file, "w") as f:
                f.write(" ".join(cmd) + "\n")
        e = json.load(open(ev))
        e = e[0] if isinstance(e, list) else e
        setting = (f"rnx2rtkp kinematic L1+L2 GPS+SBAS+Galileo, armode {mode}, elmask {elmask_deg:g}, "
                   f"rover antenna the calibrated table, base {m[f'{role}_id']}")
        rows.append({"row": rid, "mode": mode, "P_V": pct(e["P_V"]), "P_S": pct(e["P_S"]), "P_F": pct(e["P_F"]),
                     "d95_3d_m": e.get("d95_3d_m"), "d95_h_m": e.get("d95_h_m"), "epochs": e["epochs"],
                     "fixed": e["fixed"], "setting": setting})
        print(f"experiment.sh table1: {rid} rnx2rtkp {mode}: P_V {f1(pct(e['P_V']))} P_S {f1(pct(e['P_S']))} "
              f"P_F {f2(pct(e['P_F']))} %", flush=True)
    return rows


def write_rtklib_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(RTKLIB_COLUMNS)
        for r in rows:
            w.writerow([r["row"], r["mode"], f2(r["P_V"]), f2(r["P_S"]), f2(r["P_F"]),
                        "" if r["d95_3d_m"] is None else f"{r['d95_3d_m']:.4f}",
                        "" if r["d95_h_m"] is None else f"{r['d95_h_m']:.4f}", r["epochs"], r["fixed"], r["setting"]])


def add_common_args(ap):
    """The arguments every experiment on Table 1's machinery takes (table1.py, table2.py)."""
    ap.add_argument("scenario")
    ap.add_argument("--out", required=True)
    ap.add_argument("--length", default="short", choices=["short", "full"])
    ap.add_argument("--seed", type=int)
    ap.add_argument("--profile", default="default", choices=["default", "paper"])
    ap.add_argument("--bin", default=os.environ.get("LDRN_BIN", os.path.join(REPO, "build", "bin")))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_common_args(ap)
    ap.add_argument("--rows", default="", help="comma-separated row ids (default: all 15)")
    ap.add_argument("--keep", action="store_true", help="keep the simulator outputs (default: deleted at the end)")
    ap.add_argument("--reuse", action="store_true",
                    help="reuse DIR's simulator runs and rover antenna table where complete (a run cut short)")
    ap.add_argument("--no-rtklib", action="store_true", help="leave out rnx2rtkp beside the baseline row")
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
    t0 = time.time()

    pcv = calibrate_pcv(out, a, bin_, log)  # 1. the rover antenna
    sims = {}  # 2. one simulator run per rover receiver
    for r_ in rows:
        rx = dict(BASE_RX, **r_[2])
        if rx_key(rx) not in sims:
            sims[rx_key(rx)] = simulate(out, a, bin_, rx, log)

    # 3. The engine on each row; RTKLIB right after the baseline row, on its files.
    results, rtk = [], None
    for (rid, desc, rxd, sets, role, age_s, pv, ps, pf, checked) in rows:
        rx = dict(BASE_RX, **rxd)
        m = sims[rx_key(rx)]
        e = run_engine(bin_, m, role, a.profile, pcv, sets, age_s, os.path.join(out, "rows", f"{rid:02d}"),
                       f"row{rid}", log, a.reuse)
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
        if rid == 1 and not a.no_rtklib:
            elmask = float(engine_option(bin_, a.profile, "elevation_min_deg"))
            rtk = rtklib_rows(out, bin_, m, role, pcv, elmask, log, a.reuse)
            if rtk is None:
                print("experiment.sh table1: rnx2rtkp not installed (Debian package rtklib): no RTKLIB rows",
                      file=sys.stderr)
            else:
                write_rtklib_csv(os.path.join(out, "rtklib.csv"), rtk)

    write_outputs(out, a, results, time.time() - t0, rtk)
    if not a.keep:
        shutil.rmtree(os.path.join(out, "sim"), ignore_errors=True)
        shutil.rmtree(os.path.join(out, "pcv", "static"), ignore_errors=True)


def write_outputs(out, a, results, wall_s, rtk=None):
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
    if not a.no_rtklib:
        lines += ["", "RTKLIB beside the baseline row (Debian rnx2rtkp on row 1's rover, master and nav RINEX; "
                  "same ldrn_eval schedule and 0.30 m rule; rtklib.csv):", ""]
        if rtk is None:
            lines.append("rnx2rtkp not installed (Debian package rtklib): no RTKLIB rows.")
        else:
            lines += ["| # | system | P_V | P_S | P_F | d95 3D cm | d95 H cm | epochs |", "|---|---|---|---|---|---|---|---|",
                      f"| 1 | ours, baseline | {f1(base['P_V'])} | {f1(base['P_S'])} | {f2(base['P_F'])} | "
                      f"{'' if base['d95_3d_m'] is None else format(100 * base['d95_3d_m'], '.1f')} | "
                      f"{'' if base['d95_h_m'] is None else format(100 * base['d95_h_m'], '.1f')} | {base['epochs']} |"]
            for r in rtk:
                lines.append(f"| {r['row']} | rnx2rtkp {r['mode']} | {f1(r['P_V'])} | {f1(r['P_S'])} | {f2(r['P_F'])} | "
                             f"{'' if r['d95_3d_m'] is None else format(100 * r['d95_3d_m'], '.1f')} | "
                             f"{'' if r['d95_h_m'] is None else format(100 * r['d95_h_m'], '.1f')} | {r['epochs']} |")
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
