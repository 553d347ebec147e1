#!/usr/bin/env python3
"""Trim a RINEX 3 observation file to some systems and the first N epochs, or a RINEX 3
navigation file to some systems. Used once to make the bundled excerpt in tests/data:

  trim_rinex.py obs IN OUT --systems GE --epochs 180
  trim_rinex.py nav IN OUT --systems GE
"""
import argparse


def trim_obs(src, dst, systems, max_epochs):
    out, n_epochs, keep_sat = [], 0, False
    with open(src) as f:
        lines = f.read().splitlines()
    i = 0
    in_header = True
    skip_types = False
    for line in lines:
        if in_header:
            label = line[60:].strip()
            if label == "SYS / # / OBS TYPES":
                if line[0] != " ":
                    skip_types = line[0] not in systems
                if skip_types:
                    continue
            if label == "SYS / PHASE SHIFT" and line[0] not in systems:
                continue
            if label == "TIME OF LAST OBS":  # optional record; no longer true after trimming
                continue
            out.append(line)
            if label == "END OF HEADER":
                in_header = False
            continue
        if line.startswith(">"):
            n_epochs += 1
            if n_epochs > max_epochs:
                break
            epoch_line = line
            out.append(None)  # placeholder for the epoch line with the new count
            idx = len(out) - 1
            count = 0
            continue
        if line[:1] in systems:
            out.append(line)
            count += 1
            out[idx] = epoch_line[:32] + "%3d" % count + epoch_line[35:]
    with open(dst, "w") as f:
        f.write("\n".join(out) + "\n")


def trim_nav(src, dst, systems):
    out, in_header, keep = [], True, False
    with open(src) as f:
        for line in f.read().splitlines():
            if in_header:
                out.append(line)
                if line[60:].strip() == "END OF HEADER":
                    in_header = False
                continue
            if line[:1] != " ":
                keep = line[:1] in systems
            if keep:
                out.append(line)
    with open(dst, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("kind", choices=["obs", "nav"])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--systems", default="GE")
    ap.add_argument("--epochs", type=int, default=180)
    a = ap.parse_args()
    if a.kind == "obs":
        trim_obs(a.src, a.dst, a.systems, a.epochs)
    else:
        trim_nav(a.src, a.dst, a.systems)
