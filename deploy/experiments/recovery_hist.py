#!/usr/bin/env python3
"""Issue 10, Show 1 as a picture: per signal family (GPS L1 C/A, Galileo E1, SBAS L1), the time
from a return of the direct path to full-cycle lock, as a histogram over the configurations of a
receiver_recovery.sh run (its events.csv; the last bin: never within the return's visibility run).

    recovery_hist.py OUT_DIR [TITLE]

Writes OUT_DIR/recovery_hist_families.png (gnuplot, one panel per family, one bar colour per
configuration) and OUT_DIR/hist_<family>.dat (the counts), and prints per family and
configuration: returns, recovered, p50 / p90 ms (over the recovered ones)."""
import csv
import os
import subprocess
import sys

EDGES = [0, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 1e8]
NAMES = ['<50ms', '50-100ms', '0.1-0.2s', '0.2-0.5s', '0.5-1s', '1-2s', '2-5s', '5-10s', '10-20s', '>20s', 'never']
FAMILIES = [('gps_l1ca', 'GPS L1 C/A'), ('gal_e1', 'Galileo E1'), ('sbas_l1', 'SBAS L1')]


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def main():
    out = sys.argv[1]
    title = sys.argv[2] if len(sys.argv) > 2 else os.path.basename(os.path.normpath(out))
    ev = list(csv.DictReader(open(f'{out}/events.csv')))
    labels = []
    for e in ev:
        if e['label'] not in labels:
            labels.append(e['label'])
    print('| config | family | returns | recovered | p50 ms | p90 ms |')
    print('|---|---|---|---|---|---|')
    panels = []
    for fam, name in FAMILIES:
        rows = [e for e in ev if e['family'] == fam]
        if not rows:
            continue
        with open(f'{out}/hist_{fam}.dat', 'w') as f:
            f.write('bin ' + ' '.join(labels) + '\n')
            for i, b in enumerate(NAMES):
                counts = []
                for l in labels:
                    n = 0
                    for e in rows:
                        if e['label'] != l:
                            continue
                        if not e['recovery_s']:
                            n += b == 'never'
                        elif b != 'never':
                            n += EDGES[i] <= float(e['recovery_s']) < EDGES[i + 1]
                    counts.append(str(n))
                f.write(b + ' ' + ' '.join(counts) + '\n')
        for l in labels:
            r = [float(e['recovery_s']) for e in rows if e['label'] == l and e['recovery_s']]
            n = sum(1 for e in rows if e['label'] == l)
            p50 = f'{pct(r, .5) * 1e3:.0f}' if r else '—'
            p90 = f'{pct(r, .9) * 1e3:.0f}' if r else '—'
            print(f'| {l} | {fam} | {n} | {len(r)} | {p50} | {p90} |')
        panels.append((fam, name))
    if not panels:
        return
    plots = []
    for fam, name in panels:
        plots.append(f"set title '{name}: return of the direct path -> full-cycle lock ({title})'; "
                     f"plot for [i=2:{len(labels) + 1}] '{out}/hist_{fam}.dat' using i:xtic(1)")
    cmd = (f"set terminal pngcairo noenhanced size 1300,{380 * len(panels)}; set output '{out}/recovery_hist_families.png'; "
           f"set multiplot layout {len(panels)},1; set style data histograms; set style histogram clustered gap 1; "
           "set style fill solid 0.8 border -1; set key autotitle columnheader top center horizontal font ',8'; "
           "set ylabel 'returns'; set yrange [0:*]; " + '; '.join(plots) + '; unset multiplot')
    try:
        subprocess.run(['gnuplot', '-e', cmd], check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        print(f'recovery_hist.py: gnuplot failed: {e}', file=sys.stderr)


if __name__ == '__main__':
    main()
