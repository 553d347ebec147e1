#!/usr/bin/env python3
"""The paper's Table-2 protocol on the real-data bench (issue 10): the ladder of
deploy/experiments/table2_ladder.toml applied to real rover/base pairs under the bench's
street-canyon blockage (bench/realdata/run.sh), against rnx2rtkp on the same degraded files.

    bench/realdata/table2.py [--out DIR] [--datasets "matrtklib_static ..."] [--seeds "1 2 ..."]
                             [--held-back] [--ladder FILE] [--reference best|instantaneous|continuous|fix-and-hold]
                             [--stop-at-first] [--reuse]

For every rung, bench/realdata/run.sh runs `ldrn_rover rtk` at the defaults plus the rung's
--set list (tool ldrn_default) on the clean files and every blockage seed (rnx2rtkp with the
data folder's confs, L1+L2, only with rung 0: the degraded files are the same for every rung, one
seed one drive). Per dataset, on the TUNING seeds pooled (failures and successes summed over the
seeds; the same epochs for every tool): the reference is the rnx2rtkp mode with the most correct
fixes (a tie goes to the lower P_F) or --reference, its P_F the target, and the chosen rung the
first whose pooled P_F is at most it (else the ladder is exhausted and its last rung shown). The
held-back seeds (--held-back: run.sh's 9001-9005) are then only reported at the chosen rung, the
defaults and each mode: nothing is chosen on them.

--stop-at-first stops the ladder once every dataset has met its target (the rungs above are
then not run); --reuse keeps a DIR/rung_KK that run.sh finished (its results.md written) instead
of running it again. Writes DIR/table2_realdata.md and .csv and DIR/rung_KK/ (each run.sh
output). Exit 77 without rnx2rtkp or ../shared/data.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "deploy", "experiments"))
import table2  # noqa: E402  (the ladder loader)

MODES = ["instantaneous", "continuous", "fix-and-hold"]


def die(msg, code=2):
    print(f"table2.py: {msg}", file=sys.stderr)
    sys.exit(code)


def load_rung(d):
    """{(dataset, section): {tool: {F, S, N, fixed, d95h_max, seeds}}} of one run.sh output."""
    out = {}
    runs = os.path.join(d, "runs")
    for ds in sorted(os.listdir(runs)):
        for sc in sorted(os.listdir(os.path.join(runs, ds))):
            w = os.path.join(runs, ds, sc)
            ev = os.path.join(w, "eval.json")
            if not os.path.exists(ev):
                die(f"{ev} missing (see {w}/*.log)")
            section = open(os.path.join(w, "section")).read().strip()
            if sc == "rewrite":
                continue  # the no-op degradation (run.sh's check that rewriting changes nothing)
            for e in json.load(open(ev)):
                t = out.setdefault((ds, section), {}).setdefault(
                    e["label"], {"F": 0, "S": 0, "N": 0, "fixed": 0, "d95h_max": None, "seeds": 0})
                t["F"] += e["failures"]
                t["S"] += e["successes"]
                t["N"] += e["epochs"]
                t["fixed"] += e["fixed"]
                t["seeds"] += 1
                if e.get("d95_h_m") is not None:
                    t["d95h_max"] = max(t["d95h_max"] or 0.0, e["d95_h_m"])
    return out


def reference(rtk, ds, which):
    """The reference mode of dataset ds on the tuning seeds pooled, and why."""
    tun = rtk.get((ds, "tuning"))
    if not tun:
        die(f"{ds}: no tuning runs")
    modes = [m for m in MODES if f"rnx2rtkp_{m}" in tun]
    if not modes:
        die(f"{ds}: no rnx2rtkp runs (data folder without rtklib confs?)")
    if which != "best":
        if which not in modes:
            die(f"{ds}: no rnx2rtkp {which} run")
        return which, "--reference", modes
    best = max(modes, key=lambda m: (tun[f"rnx2rtkp_{m}"]["S"], -tun[f"rnx2rtkp_{m}"]["F"]))
    return best, "most correct fixes on the tuning seeds", modes


def meets(rtk, res, ds, which):
    """Our tuning-seed P_F at most the reference's (on the epoch counts)."""
    ref = reference(rtk, ds, which)[0]
    R, o = rtk[(ds, "tuning")][f"rnx2rtkp_{ref}"], res[(ds, "tuning")]["ldrn_default"]
    if o["N"] != R["N"]:
        die(f"{ds}: {o['N']} epochs against rnx2rtkp's {R['N']}")
    return o["F"] * R["N"] <= R["F"] * o["N"]


def pc(n, d):
    return "" if d == 0 else f"{100.0 * n / d:.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="")
    ap.add_argument("--datasets", default="matrtklib_static")
    ap.add_argument("--seeds", default="1 2 3 4 5 6 7 8")
    ap.add_argument("--held-back", action="store_true")
    ap.add_argument("--ladder", default=table2.DEFAULT_LADDER)
    ap.add_argument("--reference", default="best", choices=["best"] + MODES)
    ap.add_argument("--stop-at-first", action="store_true")
    ap.add_argument("--reuse", action="store_true")
    a = ap.parse_args()
    if shutil.which("rnx2rtkp") is None:
        die("rnx2rtkp not installed (Debian package rtklib): no reference", 77)
    out = os.path.abspath(a.out or subprocess.run(["mktemp", "-d", "/tmp/ldrn_table2_real.XXXXXX"],
                                                  capture_output=True, text=True, check=True).stdout.strip())
    os.makedirs(out, exist_ok=True)
    ladder = table2.load_ladder(os.path.abspath(a.ladder))
    bench = os.path.join(HERE, "run.sh")
    rungs = []
    for i, (name, sets) in enumerate(ladder):
        d = os.path.join(out, f"rung_{i:02d}")
        cmd = [bench, "--out", d, "--datasets", a.datasets, "--seeds", a.seeds, "--tools", "ldrn_default"]
        if a.held_back:
            cmd.append("--held-back")
        if sets:
            cmd += ["--set", " ".join(sets)]
        if i > 0:
            cmd.append("--no-rtklib")
        print(f"table2.py: rung {i} ({name}): {' '.join(cmd)}", flush=True)
        if not (a.reuse and os.path.exists(os.path.join(d, "results.md"))):
            with open(os.path.join(out, f"rung_{i:02d}.log"), "w") as f:
                r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
            if r.returncode == 77:
                die("bench/realdata/run.sh: no ../shared/data", 77)
            if r.returncode != 0:
                die(f"run.sh failed ({r.returncode}), log {out}/rung_{i:02d}.log")
        rungs.append((i, name, sets, load_rung(d)))
        if a.stop_at_first and all(meets(rungs[0][3], rungs[-1][3], ds, a.reference) for ds in a.datasets.split()):
            break

    rtk = rungs[0][3]
    lines = ["# Table-2 protocol on the real-data bench", "",
             f"{len(rungs)} of {len(ladder)} rungs run{' (--stop-at-first)' if a.stop_at_first else ''}.", "",
             f"Ladder {os.path.relpath(os.path.abspath(a.ladder), REPO)}; datasets {a.datasets}; tuning seeds "
             f"{a.seeds}{'; held-back seeds 9001-9005 reported, not used' if a.held_back else ''}. P_F and "
             "availability pooled over the seeds (wrong-fix epochs / epochs); d95h: the worst seed's.", ""]
    rows = []
    for ds in a.datasets.split():
        ref, why, modes = reference(rtk, ds, a.reference)
        R = rtk[(ds, "tuning")][f"rnx2rtkp_{ref}"]
        chosen, met = None, False
        for (i, name, sets, res) in rungs:
            if meets(rtk, res, ds, a.reference):
                chosen, met = i, True
                break
        if chosen is None:
            chosen = rungs[-1][0]
        status = (f"met at rung {chosen} ({rungs[chosen][1]})" if met else
                  f"ladder exhausted (last rung {chosen} shown)")
        lines += [f"## {ds}", "", f"Reference rnx2rtkp {ref} ({why}): P_F {pc(R['F'], R['N'])} % "
                  f"({R['F']} of {R['N']} epochs). Protocol: {status}.", "",
                  "| section | system | availability % | P_F % | wrong / epochs | worst d95h cm |", "|---|---|---|---|---|---|"]
        for section in ("tuning", "held_back", "clean"):
            if (ds, section) not in rtk:
                continue
            show = [(f"LDRN rung {chosen} (chosen)" if met else f"LDRN rung {chosen} (exhausted)",
                     rungs[chosen][3][(ds, section)]["ldrn_default"], chosen)]
            if chosen != 0:
                show.append(("LDRN rung 0 (defaults)", rungs[0][3][(ds, section)]["ldrn_default"], 0))
            show += [(f"rnx2rtkp {m}{' (reference)' if m == ref else ''}", rtk[(ds, section)][f"rnx2rtkp_{m}"], "")
                     for m in modes]
            for (sysname, t, rung) in show:
                d95 = "" if t["d95h_max"] is None else f"{100 * t['d95h_max']:.1f}"
                lines.append(f"| {section} ({t['seeds']} runs) | {sysname} | {pc(t['fixed'], t['N'])} | "
                             f"{pc(t['F'], t['N'])} | {t['F']} / {t['N']} | {d95} |")
                rows.append([ds, section, sysname, rung, pc(t["fixed"], t["N"]), pc(t["F"], t["N"]), t["F"], t["N"],
                             d95, ref, int(met)])
        lines += ["", "Every rung, tuning seeds pooled:", "", "| rung | name | availability % | P_F % | wrong / epochs |",
                  "|---|---|---|---|---|"]
        for (i, name, sets, res) in rungs:
            o = res[(ds, "tuning")]["ldrn_default"]
            lines.append(f"| {i} | {name} | {pc(o['fixed'], o['N'])} | {pc(o['F'], o['N'])} | {o['F']} / {o['N']} |")
        lines.append("")
    with open(os.path.join(out, "table2_realdata.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["dataset", "section", "system", "rung", "availability", "P_F", "wrong_fixes", "epochs",
                    "worst_d95_h_cm", "reference_mode", "met"])
        w.writerows(rows)
    with open(os.path.join(out, "table2_realdata.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"table2.py: {out}/table2_realdata.md")


if __name__ == "__main__":
    main()
