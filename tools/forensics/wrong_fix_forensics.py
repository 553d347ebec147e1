#!/usr/bin/env python3
"""Wrong-fix forensics on a simulator run (issue 11 Show 3).

For each fixed epoch of an ldrn_rover .pos, compares every fixed DD integer (the .fixed_dd.csv)
with the simulator's truth (ambiguities.csv: per receiver, satellite and signal the undifferenced
integer from each lock event on, path 'reflected' = the carrier holds no integer: a half-cycle
slip at that receiver, or a reflected-only rover signal) and labels each wrong DD by what is on
its four undifferenced signals:
  half_base / half_rover  an unflagged half-cycle slip left the phase at N + 1/2 at that receiver
  nlos                    the rover signal is reflected-only (visibility.csv state 'reflected')
  slip_rover / slip_base  an unflagged whole-cycle slip happened on that signal in the last
                          --slip-window-s (the fix itself is one-epoch: old slips do not matter)
  none                    none of the above (the float / search / screening chose wrong integers)
A DD is "wrong" when its fixed integer differs from the truth by >= 1 cycle; with a half-cycle
state the truth is N + 1/2 and |err| = 1/2 is the minimum (counted as 'half').

Usage: wrong_fix_forensics.py SIMDIR POS [--base MAST] [--rover ROVR]
Prints a summary; --csv OUT writes one row per wrong DD.
"""
import argparse
import bisect
import collections
import csv
import math
import sys

BAND_SIG = {'1': ('1C', '1X'), '2': ('2X', '2L', '2S')}


def load_amb(path, receivers):
    amb = collections.defaultdict(list)  # (rx, sat, sig) -> [(t, n, path)]
    with open(path) as f:
        r = csv.DictReader(f)
        for row in r:
            if row['receiver'] not in receivers:
                continue
            t = float(row['gps_tow_s']) + 604800.0 * int(row['gps_week'])
            amb[(row['receiver'], row['sat'], row['signal'])].append((t, float(row['ambiguity_cyc']), row['path']))
    for v in amb.values():
        v.sort()
    return amb


def amb_at(amb, rx, sat, band, t):
    for sig in BAND_SIG[band]:
        v = amb.get((rx, sat, sig))
        if not v:
            continue
        i = bisect.bisect_right([e[0] for e in v], t + 1e-3) - 1
        if i < 0:
            return None
        return v, i, sig
    return None


def events_since(v, i, t, window):
    return sum(1 for e in v[: i + 1] if e[0] > t - window)


def load_vis(path, rover, times):
    vis = {}
    with open(path) as f:
        r = csv.reader(f)
        next(r)
        for row in r:
            if row[2] != rover:
                continue
            t = round(float(row[1]) + 604800.0 * int(row[0]), 1)
            if t not in times:
                continue
            vis[(t, row[3], row[4])] = (row[5], float(row[6]), float(row[7]))
    return vis


def llh_to_ecef(lat, lon, h):
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    la, lo = math.radians(lat), math.radians(lon)
    n = a / math.sqrt(1 - e2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo), (n * (1 - e2) + h) * math.sin(la))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('simdir')
    ap.add_argument('pos')
    ap.add_argument('--base', default='MAST')
    ap.add_argument('--rover', default='ROVR')
    ap.add_argument('--slip-window-s', type=float, default=30.0)
    ap.add_argument('--csv')
    a = ap.parse_args()
    truth = {}
    with open(a.simdir + '/truth.csv') as f:
        r = csv.DictReader(f)
        for row in r:
            t = round(float(row['gps_tow_s']) + 604800.0 * int(row['gps_week']), 1)
            truth[t] = (float(row['x_ecef_m']), float(row['y_ecef_m']), float(row['z_ecef_m']))
    # map pos times to tow: read fixed_dd instead (it has week/tow)
    dd = collections.defaultdict(list)
    with open(a.pos + '.fixed_dd.csv') as f:
        r = csv.DictReader(f)
        for row in r:
            t = round(float(row['gps_tow_s']) + 604800.0 * int(row['gps_week']), 1)
            dd[t].append((row['sat'], row['ref'], row['band'], int(row['n_cyc'])))
    # pos epochs in tow order: match by order of fixed epochs
    pos_rows = []
    import datetime
    gps0 = datetime.datetime(1980, 1, 6)
    with open(a.pos) as f:
        for line in f:
            if line.startswith('%'):
                continue
            p = line.split()
            dt = datetime.datetime.strptime(p[0] + ' ' + p[1], '%Y/%m/%d %H:%M:%S.%f')
            t = round((dt - gps0).total_seconds(), 1)
            pos_rows.append((t, int(p[5]), float(p[2]), float(p[3]), float(p[4]), int(p[6]), float(p[14])))
    amb = load_amb(a.simdir + '/ambiguities.csv', {a.rover, a.base})
    wrong_t = set()
    err = {}
    fixed = 0
    for t, q, lat, lon, h, ns, ratio in pos_rows:
        if q != 1 or t not in truth:
            continue
        fixed += 1
        x = llh_to_ecef(lat, lon, h)
        e = math.dist(x, truth[t])
        err[t] = (e, ns, ratio)
        if e > 0.3:
            wrong_t.add(t)
    vis = load_vis(a.simdir + '/visibility.csv', a.rover, set(t for t in wrong_t))
    t0 = pos_rows[0][0]
    cause_epoch = collections.Counter()
    cause_dd = collections.Counter()
    err_cyc = collections.Counter()
    n_wrong_dd_hist = collections.Counter()
    rows = []
    for t in sorted(wrong_t):
        labels_epoch = set()
        nw = 0
        for sat, ref, band, n in dd.get(t, []):
            parts = {}
            ok = True
            truth_dd = 0.0
            lab = []
            for rx, s, sign in ((a.rover, sat, 1), (a.rover, ref, -1), (a.base, sat, -1), (a.base, ref, 1)):
                r = amb_at(amb, rx, s, band, t)
                if r is None:
                    ok = False
                    break
                v, i, sig = r
                tt, nn, path = v[i]
                frac = 0.0
                if path == 'reflected':
                    st = vis.get((t, s, sig), ('?',))[0] if rx == a.rover else 'los'
                    if rx == a.rover and st == 'reflected':
                        lab.append('nlos_rover_' + ('sat' if s == sat else 'ref'))
                    else:
                        frac = 0.5
                        lab.append('half_' + ('rover' if rx == a.rover else 'base') + '_' + ('sat' if s == sat else 'ref'))
                else:
                    if rx == a.rover:
                        st = vis.get((t, s, sig), ('?',))[0]
                        if st == 'reflected':
                            lab.append('nlos_rover_' + ('sat' if s == sat else 'ref'))
                ns_ = events_since(v, i, t, a.slip_window_s)
                if ns_ > 0 and not (i == 0 or v[i][0] <= t0):
                    lab.append('recent_event_' + ('rover' if rx == a.rover else 'base'))
                truth_dd += sign * (nn + frac)
            if not ok:
                continue
            e = n - truth_dd
            if abs(e) < 0.25:
                continue
            nw += 1
            key = ','.join(sorted(set(l for l in lab if not l.startswith('recent')))) or 'none'
            cause_dd[key] += 1
            err_cyc[(band, round(e * 2) / 2)] += 1
            labels_epoch.add(key)
            rows.append((t, sat, ref, band, n, truth_dd, e, key, ';'.join(lab)))
        n_wrong_dd_hist[nw] += 1
        cause_epoch[' | '.join(sorted(labels_epoch)) if labels_epoch else ('no_wrong_dd' if nw == 0 else '?')] += 1
    print(f'fixed {fixed}, wrong (>0.3 m) {len(wrong_t)}')
    print('wrong DDs per wrong epoch:', sorted(n_wrong_dd_hist.items()))
    print('wrong DD causes:')
    for k, v in cause_dd.most_common(25):
        print(f'  {v:6d} {k}')
    print('wrong DD errors (band, cycles):', sorted(err_cyc.items(), key=lambda x: -x[1])[:20])
    print('wrong epoch cause sets:')
    for k, v in cause_epoch.most_common(20):
        print(f'  {v:6d} {k}')
    if a.csv:
        with open(a.csv, 'w') as f:
            w = csv.writer(f)
            w.writerow(['t', 'sat', 'ref', 'band', 'n_fixed', 'n_true', 'err_cyc', 'cause', 'labels'])
            w.writerows(rows)


if __name__ == '__main__':
    main()
