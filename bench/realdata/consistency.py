#!/usr/bin/env python3
"""Table and Q-Q plot of bench/realdata/consistency.sh: reads OUT/runs/<dataset>/<scenario>/
<cfg>_<model>.{quantiles,samples}.csv (written by `ldrn_rover consistency`) and writes
OUT/consistency.csv (one row per dataset, scenario group, config, model and statistic; the
blockage seeds pooled), OUT/consistency.md and OUT/consistency.png (gnuplot: sorted normal scores
z = Φ⁻¹(u) against the standard normal quantiles, one panel per statistic; the diagonal is the
nominal distribution, a slope s means the statistic's σ is s times the model's)."""
import csv
import os
import subprocess
import sys
from statistics import NormalDist

ALPHAS = [0.5, 0.1, 0.05, 0.01, 0.001]
STATS = ["nis", "w", "q1"]


def main(out):
    runs = os.path.join(out, "runs")
    groups = {}  # (ds, group, cfg, model) -> {stat: [samples rows]}
    for ds in sorted(os.listdir(runs)):
        for sc in sorted(os.listdir(os.path.join(runs, ds))):
            d = os.path.join(runs, ds, sc)
            if not os.path.isdir(d):
                continue
            group = "clean" if sc == "clean" else "blockage"
            for f in sorted(os.listdir(d)):
                if not f.endswith(".samples.csv"):
                    continue
                cfg, model = f[: -len(".samples.csv")].rsplit("_", 1)
                g = groups.setdefault((ds, group, cfg, model), {s: [] for s in STATS})
                for r in csv.DictReader(open(os.path.join(d, f))):
                    g[r["stat"]].append((float(r["value"]), int(r["dof"]), float(r["u"]), float(r["z"])))
    rows = []
    for (ds, group, cfg, model), g in sorted(groups.items()):
        for s in STATS:
            v = g[s]
            n = len(v)
            mean = sum((x / k if k > 0 else x * x) for x, k, _, _ in v) / n if n else 0.0
            rates = [sum(1 for _, _, u, _ in v if u > 1 - a) / n if n else 0.0 for a in ALPHAS]
            # σ scale: RMS normal score (1 when z ~ N(0,1)); the Q-Q slope of the plot.
            zs = sorted(z for _, _, _, z in v)
            med = zs[n // 2] if n else 0.0
            rows.append(dict(dataset=ds, scenarios=group, config=cfg, model=model, stat=s, n=n,
                             mean_per_dof=mean, median_z=med, **{f"rate_{a}": r for a, r in zip(ALPHAS, rates)}))
    with open(os.path.join(out, "consistency.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    lines = ["| dataset | epochs | config | σ model | stat | n | mean stat/dof (1) | median z (0) | "
             + " | ".join(f"rate > q({1 - a:g}) ({a:g})" for a in ALPHAS) + " |",
             "|---|---|---|---|---|---|---|---|" + "---|" * len(ALPHAS)]
    for r in rows:
        lines.append(f"| {r['dataset']} | {r['scenarios']} | {r['config']} | {r['model']} | {r['stat']} | {r['n']} | "
                     f"{r['mean_per_dof']:.3f} | {r['median_z']:.2f} | "
                     + " | ".join(f"{r[f'rate_{a}']:.4f}" for a in ALPHAS) + " |")
    open(os.path.join(out, "consistency.md"), "w").write(
        "nominal: mean 1, median z 0, each rate equal to the α in its header. "
        "Blockage seeds pooled; w: two-sided (|w|).\n\n" + "\n".join(lines) + "\n")
    print("\n".join(lines))
    plot(out, groups)


def plot(out, groups):
    nd = NormalDist()
    dat = os.path.join(out, "qq")
    os.makedirs(dat, exist_ok=True)
    series = {s: [] for s in STATS}
    for (ds, group, cfg, model), g in sorted(groups.items()):
        if cfg != "default":
            continue
        for s in STATS:
            zs = sorted(z for _, _, _, z in g[s])
            n = len(zs)
            if n < 5:
                continue
            step = max(1, n // 400)
            path = os.path.join(dat, f"{ds}_{group}_{model}_{s}.dat")
            with open(path, "w") as f:
                for i in range(0, n, step):
                    f.write(f"{nd.inv_cdf((i + 0.5) / n):.4f} {zs[i]:.4f}\n")
            series[s].append((path, f"{ds} {group} {model}"))
    gp = ["set terminal pngcairo size 1500,500 noenhanced", f"set output '{os.path.join(out, 'consistency.png')}'",
          "set multiplot layout 1,3", "set key top left font ',8'", "set grid",
          "set xlabel 'nominal normal quantile'", "set ylabel 'empirical normal score z'", "set xrange [-4:4]",
          "set yrange [-9:5]"]
    titles = {"nis": "float NIS ~ chi2(dof)", "w": "code w-test |w| (two-sided)", "q1": "integer fit q1 ~ chi2(n)"}
    for s in STATS:
        if not series[s]:
            continue
        parts = [f"'{p}' using 1:2 with lines title '{t}'" for p, t in series[s]] + ["x title 'nominal' dt 2 lc 'black'"]
        gp += [f"set title '{titles[s]} (defaults; fixed-correct epochs)'", "plot " + ", ".join(parts)]
    gp.append("unset multiplot")
    try:
        subprocess.run(["gnuplot"], input="\n".join(gp), text=True, check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"consistency.py: no PNG ({e})", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1])
