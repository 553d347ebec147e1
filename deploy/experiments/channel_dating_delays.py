#!/usr/bin/env python3
"""Per started channel of an `ldrn_receiver --trace` (issue 10, the assisted anchor): the delay
from the channel's start (its first trace row: acquisition hand-over) to tracking, to its first
dated instant (a transmit time: its observations are published) and to its first published
full-cycle instant (dated, half cycle resolved, s_theta >= LOCK_MIN), by signal family.

    channel_dating_delays.py [--min-start-s 10] [--lock-min 0.5] LABEL=TRACE.csv ...

Channels started before --min-start-s (the cold start) are left out. Prints a markdown table:
channels, never dated within the channel's life (censored), p50 / p90 / max of each delay."""
import argparse, csv, sys

FAM = {'G1C': 'gps_l1ca', 'E1X': 'gal_e1', 'S1C': 'sbas_l1', 'G2X': 'gps_l2c', 'G2L': 'gps_l2c'}


def pct(v, q):
    if not v:
        return None
    v = sorted(v)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def fmt(x):
    return '—' if x is None else f'{x * 1e3:.0f}'


def channels(path, min_start, lock_min):
    ch = {}
    with open(path) as f:
        rows = (l for l in f if not l.startswith('#'))
        for r in csv.DictReader(rows):
            key = (r['sat'], r['signal'], r['serial'])
            t = float(r['t_s'])
            c = ch.setdefault(key, {'start': t, 'end': t, 'tracking': None, 'dated': None, 'full': None})
            c['end'] = t
            if c['tracking'] is None and r['state'] == 'tracking':
                c['tracking'] = t
            dated = r.get('dated', '1') == '1'
            if c['dated'] is None and dated and r['state'] == 'tracking':
                c['dated'] = t
            ls = float(r['lock_stat']) if r['lock_stat'] else 0.0
            if c['full'] is None and dated and r['state'] == 'tracking' and r['half_cycle_resolved'] == '1' and ls >= lock_min:
                c['full'] = t
    return {k: v for k, v in ch.items() if v['start'] >= min_start}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--min-start-s', type=float, default=10.0)
    ap.add_argument('--lock-min', type=float, default=0.5)
    ap.add_argument('traces', nargs='+')
    a = ap.parse_args()
    print('| config | family | channels started | reached tracking | dated | never dated | start → tracking p50 ms | start → dated p50 / p90 / max ms | tracking → dated p50 / p90 ms | start → full-cycle published p50 / p90 ms | never full-cycle |')
    print('|---|---|---|---|---|---|---|---|---|---|---|')
    for spec in a.traces:
        label, path = spec.split('=', 1)
        ch = channels(path, a.min_start_s, a.lock_min)
        fams = sorted({FAM.get(k[0][0] + k[1], k[0][0] + k[1]) for k in ch})
        for fam in fams:
            cs = [v for k, v in ch.items() if FAM.get(k[0][0] + k[1], k[0][0] + k[1]) == fam]
            trk = [c for c in cs if c['tracking'] is not None]
            dated = [c for c in trk if c['dated'] is not None]
            full = [c for c in trk if c['full'] is not None]
            s2t = [c['tracking'] - c['start'] for c in trk]
            s2d = [c['dated'] - c['start'] for c in dated]
            t2d = [c['dated'] - c['tracking'] for c in dated]
            s2f = [c['full'] - c['start'] for c in full]
            print(f"| {label} | {fam} | {len(cs)} | {len(trk)} | {len(dated)} | {len(trk) - len(dated)} | {fmt(pct(s2t, .5))} | "
                  f"{fmt(pct(s2d, .5))} / {fmt(pct(s2d, .9))} / {fmt(max(s2d) if s2d else None)} | {fmt(pct(t2d, .5))} / {fmt(pct(t2d, .9))} | "
                  f"{fmt(pct(s2f, .5))} / {fmt(pct(s2f, .9))} | {len(trk) - len(full)} |")


if __name__ == '__main__':
    main()
