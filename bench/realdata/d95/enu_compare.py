#!/usr/bin/env python3
"""Per-epoch ENU decomposition of RTKLIB-format .pos solutions against the cssrlib_2021078 static
truth (bench/realdata/README.md "Why d95 on cssrlib_2021078 differs from rnx2rtkp's").

    enu_compare.py A.pos [B.pos ...]            mean / std ENU, p50 / d95 / max 3D of fixed epochs
    enu_compare.py --pair A.pos B.pos ...       the same, plus the per-epoch difference A - B
                                               (epochs paired by order; both fixed)
Reads both ldrn_rover's (date time ...) and rnx2rtkp's (week tow ...) llh .pos lines: columns
3-6 are latitude, longitude, ellipsoidal height, Q. --truth=X,Y,Z overrides the ECEF truth."""
import math
import sys

A_WGS, F_WGS = 6378137.0, 1 / 298.257223563
E2 = F_WGS * (2 - F_WGS)


def llh2ecef(lat, lon, h):
    la, lo = math.radians(lat), math.radians(lon)
    n = A_WGS / math.sqrt(1 - E2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
            (n * (1 - E2) + h) * math.sin(la))


def ecef2latlon(x, y, z):
    lo, p = math.atan2(y, x), math.hypot(x, y)
    la = math.atan2(z, p * (1 - E2))
    for _ in range(10):
        n = A_WGS / math.sqrt(1 - E2 * math.sin(la) ** 2)
        h = p / math.cos(la) - n
        la = math.atan2(z, p * (1 - E2 * n / (n + h)))
    return la, lo


def read_pos(path, truth):
    la, lo = ecef2latlon(*truth)
    sl, cl, so, co = math.sin(la), math.cos(la), math.sin(lo), math.cos(lo)
    out = []
    with open(path) as f:
        for line in f:
            if line.startswith('%') or not line.strip():
                continue
            p = line.split()
            x = llh2ecef(float(p[2]), float(p[3]), float(p[4]))
            d = [x[i] - truth[i] for i in range(3)]
            enu = (-so * d[0] + co * d[1], -sl * co * d[0] - sl * so * d[1] + cl * d[2],
                   cl * co * d[0] + cl * so * d[1] + sl * d[2])
            out.append((int(p[5]), enu))
    return out


def stats(rows):
    n = len(rows)
    m = [sum(r[i] for r in rows) / n for i in range(3)]
    s = [math.sqrt(sum((r[i] - m[i]) ** 2 for r in rows) / n) for i in range(3)]
    d = sorted(math.sqrt(sum(c * c for c in r)) for r in rows)
    return n, m, s, d


def line(label, rows):
    if not rows:
        return '%-28s no fixed epoch' % label
    n, m, s, d = stats(rows)
    mm = lambda v: 1e3 * v
    return ('%-28s n %2d  mean E/N/U %5.1f %5.1f %5.1f mm  std %4.1f %4.1f %4.1f  p50 %4.1f  d95 %4.1f  max %4.1f'
            % (label, n, *map(mm, m), *map(mm, s), mm(d[n // 2]), mm(d[math.ceil(0.95 * n) - 1]), mm(d[-1])))


def main(argv):
    truth = (-3962108.673, 3381309.574, 3668678.638)
    pair = False
    files = []
    for a in argv:
        if a == '--pair':
            pair = True
        elif a.startswith('--truth='):
            truth = tuple(float(v) for v in a.split('=', 1)[1].split(','))
            if len(truth) != 3:
                raise ValueError('--truth needs X,Y,Z (three numbers), got %r' % a)
        else:
            files.append(a)
    if not files or (pair and len(files) % 2):
        print(__doc__, file=sys.stderr)
        return 2
    if not pair:
        for f in files:
            print(line(f, [e for q, e in read_pos(f, truth) if q == 1]))
        return 0
    for a, b in zip(files[::2], files[1::2]):
        ra, rb = read_pos(a, truth), read_pos(b, truth)
        print(line(a, [e for q, e in ra if q == 1]))
        print(line(b, [e for q, e in rb if q == 1]))
        diff = [[x[1][i] - y[1][i] for i in range(3)] for x, y in zip(ra, rb) if x[0] == 1 and y[0] == 1]
        if not diff:
            print('  per-epoch A - B: no epoch fixed in both')
            continue
        n, m, s, _ = stats(diff)
        print('  per-epoch A - B: n %d  mean E/N/U %5.2f %5.2f %5.2f mm  std %4.2f %4.2f %4.2f mm'
              % (n, *[1e3 * v for v in m], *[1e3 * v for v in s]))
    return 0


if __name__ == '__main__':
    try:
        sys.exit(main(sys.argv[1:]))
    except (OSError, ValueError, IndexError) as e:
        print('enu_compare.py: %s' % e, file=sys.stderr)
        sys.exit(2)
