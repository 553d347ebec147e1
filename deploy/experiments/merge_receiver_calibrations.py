#!/usr/bin/env python3
"""Merges receiver calibrations of several receiver configurations into one file.

    merge_receiver_calibrations.py --out FILE CONFIG=PATH [CONFIG=PATH ...] [--station CONFIG=PATH]

Each PATH is a calibration written by `ldrn_receiver_truth --scenario ... --calibration-out`
(sim/receiver_model/receiver_calibration.hpp, format_version 1) for one receiver configuration
(deploy/experiments/calibrate_receiver.sh CONFIGS). Rows are keyed by (family, wipeoff, carrier,
l2c); for a key in several files a measured row wins over a theory row, then the file listed
first. The header keeps the first file's description of the keys and every file's summary;
made_with lists every configuration's. The text of each kept row is copied unchanged.

--station CONFIG=PATH: a calibration measured on the static stations alone (calibrate_receiver.sh
RECEIVERS=MAST STATIONS="" CONFIGS=station): its measured rows are added with site = "station"
(receiver_calibration.hpp: the simulator's stations take them, the rover the rows without a site).
A station under open sky has no blockage to re-acquire from: where such a row has no re-acquisition
event at all, its re-acquisition keys (reacq_*, code_lock_delay_s, half_cycle_s, coast_*,
full_cycle_lock_delay_s) are taken from the kept row of the same key without a site, and its note
says so; noise and slips stay the stations' own.
"""
import argparse
import re
import sys


def parse(path):
    text = open(path).read()
    header, top, rows = [], {}, []
    cur = None
    for line in text.splitlines():
        if cur is None and line.startswith("#"):
            header.append(line[2:] if line.startswith("# ") else line[1:])
            continue
        if line.strip() == "[[row]]":
            cur = []
            rows.append(cur)
            continue
        if cur is None:
            m = re.match(r'^(\w+) = (.*)$', line)
            if m:
                top[m.group(1)] = m.group(2)
        else:
            cur.append(line)
    keyed = []
    for r in rows:
        kv = {}
        for line in r:
            m = re.match(r'^(\w+) = "(.*)"$', line)
            if m:
                kv[m.group(1)] = m.group(2)
        key = (kv["family"], kv["wipeoff"], kv.get("carrier", "scalar_fixed"), kv.get("l2c", "cm_cl"), kv.get("site", "any"))
        keyed.append((key, kv.get("source", "measured"), [l for l in r if l.strip()]))
    return header, top, keyed


REACQ_KEYS = ("reacq_events", "reacq_censored", "reacq_tail_share", "reacq_horizon_s", "code_lock_delay_s", "half_cycle_s",
              "coast_blocked_lo_s", "coast_blocked_hi_s", "coast_share", "coast_events", "full_cycle_lock_delay_s")


def value(lines, k):
    return next((l.split(" = ", 1)[1] for l in lines if l.startswith(k + " = ")), None)


def station_row(lines, config, fallback):
    """A station calibration's row as a site = "station" row (re-acquisition from `fallback` if it has none)."""
    out = []
    for l in lines:
        if l.startswith("source = "):
            out.append('site = "station"')
        out.append(l)
    if int(value(lines, "reacq_events") or 0) + int(value(lines, "reacq_censored") or 0) > 0:
        return out
    if fallback is None:
        sys.exit(f"merge_receiver_calibrations.py: --station {config}: a row without re-acquisition events and no row "
                 "without a site to take them from")
    fb = {k: value(fallback, k) for k in REACQ_KEYS}
    res = []
    for l in out:
        k = l.split(" = ", 1)[0]
        if k in fb and fb[k] is not None:
            l = f"{k} = {fb[k]}"
        elif k == "note":
            l = l[:-1] + ('; no re-acquisition on the stations (open sky, static): the re-acquisition keys are the '
                          'row without a site\'s"')
        res.append(l)
    return res


def unquote(s):
    return s[1:-1].replace('\\"', '"').replace("\\\\", "\\") if s.startswith('"') else s


def quote(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("inputs", nargs="+", help="CONFIG=PATH")
    ap.add_argument("--station", help="CONFIG=PATH: rows measured on the static stations alone (site = station)")
    a = ap.parse_args()
    files = []
    for x in a.inputs:
        if "=" not in x:
            sys.exit(f"merge_receiver_calibrations.py: {x}: expected CONFIG=PATH")
        c, p = x.split("=", 1)
        files.append((c, *parse(p)))
    chosen = {}  # key -> (rank, config, lines)
    order = []
    for i, (c, _, _, rows) in enumerate(files):
        for key, source, lines in rows:
            rank = (0 if source == "measured" else 1, i)
            if key not in chosen:
                order.append(key)
            if key not in chosen or rank < chosen[key][0]:
                chosen[key] = (rank, c, lines)
    if a.station:
        if "=" not in a.station:
            sys.exit(f"merge_receiver_calibrations.py: --station {a.station}: expected CONFIG=PATH")
        c, p = a.station.split("=", 1)
        _, _, rows_s = parse(p)
        for key, source, lines in rows_s:
            if source != "measured":
                continue
            skey = key[:4] + ("station",)
            fallback = chosen.get(key[:4] + ("any",))
            if skey not in chosen:
                order.append(skey)
            chosen[skey] = ((0, len(files)), c, station_row(lines, c, fallback[2] if fallback else None))
        files.append((c, *parse(p)))
    first_header = files[0][1]
    cut = next((i for i, l in enumerate(first_header) if l.startswith("Summary at the time of writing")), len(first_header))
    header = first_header[:cut]
    header += ["Merged by deploy/experiments/merge_receiver_calibrations.py from the receiver configurations",
               "(deploy/experiments/calibrate_receiver.sh CONFIGS) " + ", ".join(c for c, *_ in files) +
               "; rows keyed by (family, wipeoff, carrier, l2c, site),",
               "carrier: scalar_fixed | scalar_adaptive | vector_adaptive, l2c: cm_cl | cl, site: station (absent: scalar_fixed,",
               "cm_cl, any)" + (f"; the site = \"station\" rows from {a.station.split('=', 1)[0]}." if a.station else "."), ""]
    for c, h, _, _ in files:
        k = next((i for i, l in enumerate(h) if l.startswith("Summary at the time of writing")), None)
        if k is None:
            continue
        header.append(f"Summary of config {c} (measured rows):")
        header += [l for l in h[k + 1:] if l.strip()]
    top = files[0][2]
    made = "; ".join("[" + c + "] " + unquote(t.get("made_with", '""')) for c, _, t, _ in files)
    out = "".join(("#\n" if not l else f"# {l}\n") for l in header)
    out += f"\nformat_version = 1\nscenario = {top.get('scenario', quote(''))}\nreceiver = {top.get('receiver', quote(''))}\n"
    out += f"made_with = {quote(made)}\n"
    for key in order:
        _, c, lines = chosen[key]
        out += "\n[[row]]\n" + "\n".join(lines) + "\n"
    open(a.out, "w").write(out)
    n = {c: sum(1 for k in order if chosen[k][1] == c) for c, *_ in files}
    print(f"merge_receiver_calibrations.py: {len(order)} rows -> {a.out} (" +
          ", ".join(f"{c}: {k}" for c, k in n.items()) + ")")


if __name__ == "__main__":
    main()
