#!/usr/bin/env python3
"""The paper's Table 2 (comparison with a commercial RTK system) on a simulated scenario.

    deploy/experiment.sh table2 SCENARIO --out DIR [--length short|full] [--seed N]
                                         [--profile default|paper] [--ladder FILE]
                                         [--reference best|instantaneous|continuous|fix-and-hold]
                                         [--stop-at-first] [--keep] [--reuse]

The protocol (deep-urban-unaided-cdgnss.tex, "Performance Comparison"): our engine's exclusion
and validation tests are tightened, at the expense of availability, until its P_F is at most the
commercial RTK system's; then availability (P_V), P_F and d95h are compared. Here:

  1. the Table-1 baseline row (deploy/experiments/table1.py: the rover receiver with data wipeoff,
     vector tracking with the adaptive B_theta, L2C CM+CL; the calibrated rover antenna; against
     the master station) is simulated once;
  2. Debian's rnx2rtkp runs on exactly that row's rover, master and nav RINEX in each of its
     ambiguity modes (table1.rtklib_rows: kinematic, L1+L2, GPS+SBAS+Galileo, our elevation
     mask, the same calibrated rover antenna), each scored by ldrn_eval on the same schedule;
     the "commercial RTK" stand-in is the mode with the most correct fixes (highest P_S; a tie
     goes to the lower P_F) unless --reference names one: the system a user would run, in the
     configuration that delivers most. Its P_F is the target;
  3. `ldrn_rover rtk` runs on the same observations at each rung of the ladder (--ladder, default
     deploy/experiments/table2_ladder.toml: each rung adds tighter settings of the validation and
     exclusion tests to the rungs before it), each scored by the same ldrn_eval call as Table 1
     (with the true integers). The chosen rung is the first, in ladder order, whose P_F is at
     most the reference's (compared on the epoch counts, not on rounded percentages); when none
     is, the ladder is exhausted, reported as such, and its last rung is shown. All rungs are run
     (the figure shows the whole ladder) unless --stop-at-first.

Writes DIR/table2.csv (system, availability, P_F, d95h: ours at the chosen rung, ours at the
defaults, each rnx2rtkp mode; beside the paper's Table 2 values), DIR/table2.md, DIR/table2.json
(the reference, the target, the chosen rung, whether it was met), DIR/ladder.csv (every rung run,
its effective --set list and scores), DIR/rtklib.csv, DIR/table2.png (availability vs P_F per rung
with RTKLIB's points and the paper's), DIR/ladder/KK/ and DIR/rtklib/ (solutions, eval.json,
commands). Exit 77 when rnx2rtkp is not installed (no reference: nothing to compare with).
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import table1  # noqa: E402  (the Table-1 machinery: simulation, antenna, engine and RTKLIB runs)

REPO = table1.REPO
DEFAULT_LADDER = os.path.join(HERE, "table2_ladder.toml")
# The paper's Table 2 (availability %, P_F %, d95h cm) and Table 1 row 1 (P_V, P_F; no d95h).
PAPER_OURS = ("PpRx-PpEngine", 77.0, 0.7, 7.5)
PAPER_COMMERCIAL = ("Commercial RTK (Septentrio AsteRx3)", 61.0, 0.8, 8.6)
PAPER_DEFAULTS = ("PpRx-PpEngine, Table 1 baseline", 87.2, 2.4, None)
COLUMNS = ["system", "role", "setting", "availability", "P_S", "P_F", "d95_h_cm", "d95_3d_cm", "epochs", "fixed",
           "paper_system", "paper_availability", "paper_P_F", "paper_d95_h_cm"]
LADDER_COLUMNS = ["rung", "name", "sets", "P_V", "P_S", "P_F", "P_F_integer", "d95_h_m", "d95_3d_m", "epochs",
                  "fixed", "failures", "meets_reference"]


def die(msg, code=2):
    print(f"experiment.sh table2: {msg}", file=sys.stderr)
    sys.exit(code)


def load_ladder(path):
    """The rungs as (name, effective --set list): each rung's `set` added to the ones before it,
    a later value of a key replacing the earlier one."""
    try:
        doc = tomllib.load(open(path, "rb"))
    except (OSError, tomllib.TOMLDecodeError) as e:
        die(f"{path}: {e}")
    rungs = doc.get("rung")
    if not isinstance(rungs, list) or not rungs:
        die(f"{path}: no [[rung]] tables")
    eff, out = {}, []
    for i, r in enumerate(rungs):
        name, sets = r.get("name"), r.get("set")
        if not isinstance(name, str) or not isinstance(sets, list) or not all(isinstance(s, str) for s in sets):
            die(f"{path}: rung {i}: needs name = \"...\" and set = [\"key=value\", ...]")
        extra = set(r) - {"name", "set"}
        if extra:
            die(f"{path}: rung {i}: unknown key(s) {', '.join(sorted(extra))}")
        for s in sets:
            k, sep, v = s.partition("=")
            if not sep or not k.strip():
                die(f"{path}: rung {i}: '{s}' is not key=value")
            eff.pop(k.strip(), None)  # keep the order in which keys were last set
            eff[k.strip()] = v.strip()
        out.append((name, [f"{k}={v}" for k, v in eff.items()]))
    return out


def check_rung(bin_, profile, i, name, sets):
    """Every rung's --set list must be accepted by the engine's option loader (before any run)."""
    cmd = [os.path.join(bin_, "ldrn_rover"), "config", "--profile", profile]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        die(f"ladder rung {i} ({name}): the engine refuses its settings: {r.stderr.strip()}")


def pick_reference(rtk, which):
    if which != "best":
        m = [r for r in rtk if r["mode"] == which]
        if not m:
            die(f"--reference {which}: no such rnx2rtkp mode")
        return m[0], f"named by --reference {which}"
    best = max(rtk, key=lambda r: (r["S"], -r["F"]))
    return best, "the mode with the most correct fixes (highest P_S; a tie goes to the lower P_F)"


def cm(x):
    return "" if x is None else f"{100 * x:.1f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    table1.add_common_args(ap)
    ap.add_argument("--ladder", default=DEFAULT_LADDER)
    ap.add_argument("--reference", default="best", choices=["best"] + [m for _, m in table1.RTKLIB_MODES])
    ap.add_argument("--stop-at-first", action="store_true", help="stop the ladder at the first rung that meets the target")
    ap.add_argument("--keep", action="store_true", help="keep the simulator outputs (default: deleted at the end)")
    ap.add_argument("--reuse", action="store_true", help="reuse DIR's simulator run, antenna table and finished runs")
    a = ap.parse_args()
    bin_ = os.path.abspath(a.bin)
    for b in ("ldrn_sim", "ldrn_rover", "ldrn_eval"):
        if not os.access(os.path.join(bin_, b), os.X_OK):
            die(f"{bin_}/{b} not built (set LDRN_BIN)")
    if shutil.which("rnx2rtkp") is None:
        die("rnx2rtkp not installed (Debian package rtklib): Table 2 has no reference to compare with", 77)
    ladder = load_ladder(os.path.abspath(a.ladder))
    for i, (name, sets) in enumerate(ladder):
        check_rung(bin_, a.profile, i, name, sets)
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    log = os.path.join(out, "table2.log")
    open(log, "w").close()
    t0 = time.time()

    # 1. The baseline row's observations and the calibrated rover antenna (as Table 1).
    pcv = table1.calibrate_pcv(out, a, bin_, log)
    m = table1.simulate(out, a, bin_, dict(table1.BASE_RX), log)

    # 2. RTKLIB on those files; the reference.
    elmask = float(table1.engine_option(bin_, a.profile, "elevation_min_deg"))
    rtk = table1.rtklib_rows(out, bin_, m, "master", pcv, elmask, log, a.reuse)
    table1.write_rtklib_csv(os.path.join(out, "rtklib.csv"), rtk)
    for r in rtk:  # integer counts for the comparison (failures and successes of the same epochs)
        e = json.load(open(os.path.join(out, "rtklib", f"eval_{r['mode']}.json")))
        e = e[0] if isinstance(e, list) else e
        r["F"], r["S"], r["N"] = e["failures"], e["successes"], e["epochs"]
    ref, why = pick_reference(rtk, a.reference)
    print(f"experiment.sh table2: reference rnx2rtkp {ref['mode']} ({why}): P_V {table1.f1(ref['P_V'])} "
          f"P_F {table1.f2(ref['P_F'])} % ({ref['F']} of {ref['N']} epochs)", flush=True)

    # 3. The ladder.
    runs, chosen = [], None
    for i, (name, sets) in enumerate(ladder):
        e = table1.run_engine(bin_, m, "master", a.profile, pcv, sets, 0.0, os.path.join(out, "ladder", f"{i:02d}"),
                              f"rung{i}", log, a.reuse)
        if e["epochs"] != ref["N"]:
            die(f"rung {i} scored {e['epochs']} epochs, rnx2rtkp {ref['N']}: not the same schedule")
        meets = e["failures"] * ref["N"] <= ref["F"] * e["epochs"]  # P_F <= the reference's, exactly
        runs.append({"rung": i, "name": name, "sets": sets, "e": e, "meets": meets})
        print(f"experiment.sh table2: rung {i} ({name}): P_V {table1.f1(table1.pct(e['P_V']))} "
              f"P_F {table1.f2(table1.pct(e['P_F']))} % ({e['failures']} epochs){' <= reference' if meets else ''}",
              flush=True)
        if meets and chosen is None:
            chosen = runs[-1]
            if a.stop_at_first:
                break
    met = chosen is not None
    if not met:
        chosen = runs[-1]

    write_outputs(out, a, rtk, ref, why, runs, chosen, met, time.time() - t0)
    if not a.keep:
        shutil.rmtree(os.path.join(out, "sim"), ignore_errors=True)
        shutil.rmtree(os.path.join(out, "pcv", "static"), ignore_errors=True)


def write_outputs(out, a, rtk, ref, why, runs, chosen, met, wall_s):
    pct, f1, f2 = table1.pct, table1.f1, table1.f2
    d0 = runs[0]
    with open(os.path.join(out, "ladder.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(LADDER_COLUMNS)
        for r in runs:
            e = r["e"]
            w.writerow([r["rung"], r["name"], "; ".join(r["sets"]), f2(pct(e["P_V"])), f2(pct(e["P_S"])),
                        f2(pct(e["P_F"])), f2(pct(e.get("P_F_integer"))),
                        "" if e.get("d95_h_m") is None else f"{e['d95_h_m']:.4f}",
                        "" if e.get("d95_3d_m") is None else f"{e['d95_3d_m']:.4f}", e["epochs"], e["fixed"],
                        e["failures"], int(r["meets"])])

    def ours(r, role, paper):
        e = r["e"]
        return {"system": f"LDRN rung {r['rung']} ({r['name']})", "role": role,
                "setting": "; ".join(r["sets"]) or "engine defaults", "availability": pct(e["P_V"]),
                "P_S": pct(e["P_S"]), "P_F": pct(e["P_F"]), "d95_h_m": e.get("d95_h_m"),
                "d95_3d_m": e.get("d95_3d_m"), "epochs": e["epochs"], "fixed": e["fixed"], "paper": paper}

    rows = [ours(chosen, "ours_chosen" if met else "ours_exhausted", PAPER_OURS)]
    if chosen is not d0:
        rows.append(ours(d0, "ours_defaults", PAPER_DEFAULTS))
    else:
        rows[0]["role"] += "_defaults"
    for r in rtk:
        is_ref = r is ref
        rows.append({"system": f"rnx2rtkp {r['mode']}", "role": "rtklib_reference" if is_ref else "rtklib",
                     "setting": r["setting"], "availability": r["P_V"], "P_S": r["P_S"], "P_F": r["P_F"],
                     "d95_h_m": r["d95_h_m"], "d95_3d_m": r["d95_3d_m"], "epochs": r["epochs"], "fixed": r["fixed"],
                     "paper": PAPER_COMMERCIAL if is_ref else None})
    with open(os.path.join(out, "table2.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in rows:
            p = r["paper"]
            w.writerow([r["system"], r["role"], r["setting"], f2(r["availability"]), f2(r["P_S"]), f2(r["P_F"]),
                        cm(r["d95_h_m"]), cm(r["d95_3d_m"]), r["epochs"], r["fixed"],
                        p[0] if p else "", f1(p[1]) if p else "", f1(p[2]) if p else "",
                        f1(p[3]) if p and p[3] is not None else ""])
    summary = {"scenario": a.scenario, "length": a.length, "seed": a.seed, "profile": a.profile,
               "ladder": os.path.relpath(os.path.abspath(a.ladder), REPO), "reference_mode": ref["mode"],
               "reference_why": why, "reference_P_F": ref["F"] / ref["N"], "reference_failures": ref["F"],
               "epochs": ref["N"], "met": met, "chosen_rung": chosen["rung"], "chosen_name": chosen["name"],
               "chosen_P_F": chosen["e"]["P_F"], "chosen_P_V": chosen["e"]["P_V"],
               "rungs_run": len(runs), "stop_at_first": a.stop_at_first, "wall_s": round(wall_s, 1)}
    with open(os.path.join(out, "table2.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.write("\n")

    status = (f"met at rung {chosen['rung']} ({chosen['name']}): P_F {f2(pct(chosen['e']['P_F']))} % "
              f"<= rnx2rtkp {ref['mode']} {f2(ref['P_F'])} %" if met else
              f"**ladder exhausted**: no rung has P_F <= rnx2rtkp {ref['mode']}'s {f2(ref['P_F'])} % "
              f"({ref['F']} of {ref['N']} epochs); the last rung ({chosen['rung']}) is shown")
    lines = [f"# Table 2 on {a.scenario} ({a.length}, seed {a.seed if a.seed is not None else 'scenario default'}, "
             f"engine profile {a.profile})", "",
             "The paper's protocol: our validation and exclusion tests tightened, rung by rung "
             f"({os.path.relpath(os.path.abspath(a.ladder), REPO)}), until P_F is at most the reference's. "
             f"Reference: rnx2rtkp {ref['mode']}, {why}.", "", f"Protocol: {status}.", "",
             "| system | availability % | P_S % | P_F % | d95h cm | paper system | paper availability % | paper P_F % | paper d95h cm |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        p = r["paper"]
        lines.append(f"| {r['system']}{' (reference)' if r['role'] == 'rtklib_reference' else ''} | "
                     f"{f1(r['availability'])} | {f1(r['P_S'])} | {f2(r['P_F'])} | {cm(r['d95_h_m'])} | "
                     f"{p[0] if p else ''} | {f1(p[1]) if p else ''} | {f1(p[2]) if p else ''} | "
                     f"{f1(p[3]) if p and p[3] is not None else ''} |")
    lines += ["", "The ladder (each rung adds its settings to the ones before):", "",
              "| rung | name | P_V % | P_S % | P_F % | P_F_int % | d95h cm | fixed | <= ref |", "|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        e = r["e"]
        lines.append(f"| {r['rung']} | {r['name']} | {f1(pct(e['P_V']))} | {f1(pct(e['P_S']))} | {f2(pct(e['P_F']))} | "
                     f"{f2(pct(e.get('P_F_integer')))} | {cm(e.get('d95_h_m'))} | {e['fixed']} | "
                     f"{'yes' if r['meets'] else 'no'} |")
    rung_sets = ", ".join(f"{r['rung']}: " + ("; ".join(r["sets"]) or "defaults") for r in runs)
    lines += ["", f"Rung settings: {rung_sets}.",
              "", f"{ref['N']} epochs, every system on the same schedule (ldrn_eval, 0.30 m); {wall_s:.0f} s wall."]
    with open(os.path.join(out, "table2.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    plot(out, a, rtk, ref, runs, chosen)


def plot(out, a, rtk, ref, runs, chosen):
    if not shutil.which("gnuplot"):
        print("experiment.sh table2: gnuplot not found: no PNG", file=sys.stderr)
        return
    pct = table1.pct
    dat = os.path.join(out, "table2.dat")
    with open(dat, "w") as f:
        f.write("# ladder: rung P_F P_V\n")
        for r in runs:
            f.write(f"{r['rung']} {pct(r['e']['P_F']):.3f} {pct(r['e']['P_V']):.3f}\n")
        f.write("\n\n# rnx2rtkp: mode P_F P_V\n")
        for r in rtk:
            f.write(f"\"{r['mode']}{' (ref.)' if r is ref else ''}\" {r['P_F']:.3f} {r['P_V']:.3f}\n")
        f.write("\n\n# paper: system P_F availability\n")
        for label, p in (("PpRx-PpEngine (Table 2)", PAPER_OURS), ("commercial RTK", PAPER_COMMERCIAL),
                         ("Table 1 baseline", PAPER_DEFAULTS)):
            f.write(f"\"paper {label}\" {p[2]} {p[1]}\n")
        f.write("\n\n# chosen rung\n")
        f.write(f"{chosen['rung']} {pct(chosen['e']['P_F']):.3f} {pct(chosen['e']['P_V']):.3f}\n")
    title = (f"{a.scenario} ({a.length}, seed {a.seed if a.seed is not None else 'default'}): "
             f"Table 2 protocol, availability vs P_F")
    subprocess.run(["gnuplot", "-e", f"data='{dat}'; out='{os.path.join(out, 'table2.png')}'; ttl='{title}'; "
                    f"refpf={ref['P_F']:.4f}", os.path.join(HERE, "table2.gp")], check=False)


if __name__ == "__main__":
    main()
