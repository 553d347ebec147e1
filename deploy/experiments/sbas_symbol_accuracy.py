#!/usr/bin/env python3
"""Show 5 of issue 8: the SBAS symbols a station published as demodulated against what the
simulator transmitted, per satellite (each at its own simulated C/N0), beside coherent BPSK.

  sbas_symbol_accuracy.py --sent IF.navsym.txt --published published.txt --ifgen-log ifgen.log
                          [--station-log station.log] [--dat ser.dat] [--latency-dat latency.dat]

--sent: the IF generator's transmit log (<week> <tow> <sat> <code> <period> <hex>, one line per
satellite signal and second); --published: the station's [symbols] published_log (<week>
<tow_first_s> <sat> <code> <period_s> <n> <hex> <latency_first_ms> <latency_last_ms>);
--ifgen-log: the "sbas_cn0 SAT DBHZ" lines of ldrn_ifgen --sbas-cn0. Theory: a coherent BPSK
decision on one 2 ms symbol, SER = Q(sqrt(2 Es/N0)) = erfc(sqrt(Es/N0)) / 2, Es/N0 = C/N0 * T_s.
Prints a markdown table; writes the table's numbers (--dat) for gnuplot and the per-batch
latencies of the first and last symbol (--latency-dat).
"""
import argparse
import math
import re
import sys


def bits_of(hexs, n):
    v = []
    for ch in hexs:
        x = int(ch, 16)
        v.extend((x >> (3 - i)) & 1 for i in range(4))
    return v[:n]


def read_sent(path):
    sent = {}  # (sat, week, tow second) -> symbols
    with open(path) as f:
        for line in f:
            if not line.strip() or line.startswith('#'):
                continue
            w, tow, sat, code, period, hexs = line.split()
            if sat[0] != 'S' or code != '1C':
                continue
            n = int(round(1.0 / float(period)))
            sent[(sat, int(w), int(round(float(tow))))] = bits_of(hexs, n)
    return sent


def quantile(v, p):
    """Nearest rank (common/metrics/percentile.hpp)."""
    s = sorted(v)
    k = max(1, math.ceil(p * len(s)))
    return s[k - 1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--sent', required=True)
    ap.add_argument('--published', required=True)
    ap.add_argument('--ifgen-log', required=True)
    ap.add_argument('--from-tow', type=float, default=0, help='score symbols transmitted from this TOW on')
    ap.add_argument('--station-log')
    ap.add_argument('--dat')
    ap.add_argument('--latency-dat')
    a = ap.parse_args()

    cn0 = {}
    with open(a.ifgen_log) as f:
        for line in f:
            m = re.match(r'sbas_cn0 (\S+) ([0-9.]+)', line)
            if m:
                cn0[m.group(1)] = float(m.group(2))
    sent = read_sent(a.sent)

    raw = {}   # sat -> [wrong, compared, unmatched]
    wrong_t = {}  # sat -> transmit times (ms) of the wrong raw symbols
    corr = {}  # sat -> [wrong, compared, streams]
    lat_first, lat_last = [], []
    with open(a.published) as f:
        for line in f:
            if not line.strip() or line.startswith('#'):
                continue
            w, tow0, sat, code, period, n, hexs, lf, ll = line.split()
            n = int(n)
            period = float(period)
            syms = bits_of(hexs, n)
            is_corr = n == 500
            acc = (corr if is_corr else raw).setdefault(sat, [0, 0, 0])
            if is_corr:
                acc[2] += 1
            else:
                lat_first.append(float(lf))
                lat_last.append(float(ll))
            t0_ms = int(round(float(tow0) * 1000))
            for k, b in enumerate(syms):
                t_ms = t0_ms + int(round(k * period * 1000))
                sec, off = divmod(t_ms, 1000)
                if sec < a.from_tow:
                    continue
                s = sent.get((sat, int(w), sec))
                if s is None:
                    if not is_corr:
                        acc[2] += 1
                    continue
                w_ = s[off // 2] != b
                acc[0] += w_
                acc[1] += 1
                if w_ and not is_corr:
                    wrong_t.setdefault(sat, []).append(t_ms)

    print('| satellite | simulated C/N0 | symbols compared | wrong | SER measured | inverted runs (symbols) | SER without them | coherent BPSK SER | corrected messages (wrong symbols) |')
    print('|---|---|---|---|---|---|---|---|---|')
    rows = []
    for sat in sorted(set(raw) | set(cn0)):
        c = cn0.get(sat)
        wrong, n, _ = raw.get(sat, [0, 0, 0])
        es_n0 = 10 ** (c / 10) * 0.002 if c is not None else None
        theory = 0.5 * math.erfc(math.sqrt(es_n0)) if es_n0 is not None else None
        ser = wrong / n if n else None
        # Runs of >= 20 consecutive wrong symbols: the carrier loop slipped half a cycle and the
        # symbols came out inverted until the next message re-resolved the polarity.
        runs, cur = [], 0
        prev = None
        for t in wrong_t.get(sat, []):
            cur = cur + 1 if prev is not None and t - prev == 2 else 1
            if cur == 1 and runs and runs[-1] < 20:
                runs.pop()
            if cur == 1:
                runs.append(1)
            else:
                runs[-1] = cur
            prev = t
        inv = [r for r in runs if r >= 20]
        ser_x = (wrong - sum(inv)) / (n - sum(inv)) if n else None
        cw, cn, cs = corr.get(sat, [0, 0, 0])
        print('| {} | {} | {} | {} | {} | {} | {} | {} | {} |'.format(
            sat, f'{c:.1f} dB-Hz' if c is not None else '?', n, wrong,
            f'{ser:.2e}' if ser is not None else '-', f'{len(inv)} ({sum(inv)})',
            f'{ser_x:.2e}' if ser_x is not None else '-', f'{theory:.2e}' if theory is not None else '-',
            f'{cs} ({cw} of {cn})' if cs else '-'))
        if c is not None:
            rows.append((c, ser, theory, wrong, n, ser_x))
    if lat_first:
        print()
        print(f'raw batches: {len(lat_first)}; latency of a batch\'s first symbol p50 {quantile(lat_first, 0.5):.1f} ms, '
              f'p99 {quantile(lat_first, 0.99):.1f} ms; of its last symbol p50 {quantile(lat_last, 0.5):.1f} ms, '
              f'p99 {quantile(lat_last, 0.99):.1f} ms')
    if a.station_log:
        with open(a.station_log) as f:
            for line in f:
                if 'SBAS symbols' in line or 'SBAS corrected' in line:
                    print(line.rstrip().split(']: ', 1)[-1])
    if a.dat:
        with open(a.dat, 'w') as f:
            f.write('# cn0_dbhz ser_measured ser_theory wrong compared ser_without_inverted_runs (ser 0: none wrong)\n')
            for c, ser, th, wrong, n, ser_x in sorted(rows):
                f.write(f'{c:.2f} {ser if ser is not None else 0:.6e} {th:.6e} {wrong} {n} {ser_x if ser_x is not None else 0:.6e}\n')
    if a.latency_dat:
        with open(a.latency_dat, 'w') as f:
            f.write('# latency_first_ms latency_last_ms (per raw batch)\n')
            for x, y in zip(lat_first, lat_last):
                f.write(f'{x:.3f} {y:.3f}\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
