#!/usr/bin/env python3
"""One line per family of a vector_moving.sh run: phase σ at 40 dB-Hz (from the scorer's summary)
and the unflagged phase steps of slips.csv by size: full cycles (|step| ≥ 0.75, within ¼ of an
integer), half cycles (|step| within ⅛ of an odd half), other (quarter-ish) steps.

    vector_moving_summary.py DIR [DIR ...]   (each DIR = OUT_DIR/<config><TAG>)
"""
import csv, re, sys

for d in sys.argv[1:]:
    summ = open(f'{d}/summary.txt').read()
    fams = {}
    for line in summ.splitlines():
        m = re.match(r'(\w+)\s.*phase\s+([\d.]+) mm at 40 dB-Hz \| slips (\d+) in (\d+) s', line)
        if m:
            fams[m.group(1)] = [float(m.group(2)), int(m.group(3)), int(m.group(4)), 0, 0, 0]
    fam_of = {'1C': 'gps_l1ca', '2X': 'gps_l2c', '2L': 'gps_l2c', '1X': 'gal_e1'}
    for r in csv.DictReader(open(f'{d}/truth/slips.csv')):
        f = 'sbas_l1' if r['sat'].startswith('S') else fam_of.get(r['signal'], r['signal'])
        if f not in fams:
            continue
        s = abs(float(r['step_cyc']))
        if s >= 0.75 and abs(s - round(s)) <= 0.25:
            fams[f][3] += 1
        elif abs(s - 0.5 - round(s - 0.5)) <= 0.125:
            fams[f][4] += 1
        else:
            fams[f][5] += 1
    cells = []
    for f in ('gps_l1ca', 'gps_l2c', 'gal_e1', 'sbas_l1'):
        if f in fams:
            p, n, e, full, half, other = fams[f]
            cells.append(f'{f} {p:.2f} mm, {n} in {e} s ({full} full/{half} half/{other} other)')
    print(f'{d}: ' + '; '.join(cells))
