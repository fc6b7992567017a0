"""Plot the complexity benchmark's sweep: operations per step against n for each filter (log
scale), and the predicted time per step on each MCU profile.

usage: plot_complexity.py complexity.csv complexity.png [--rate=HZ] [--budget=FRACTION]

Reads the CSV written by complexity_benchmark (one row per filter, scalar, n and cost profile).
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    opts = dict(a[2:].split("=", 1) for a in argv[1:] if a.startswith("--") and "=" in a)
    if len(args) != 2:
        sys.stderr.write(__doc__)
        return 2
    src, dst = args
    rate = float(opts.get("rate", "26"))
    budget = float(opts.get("budget", "0.1"))
    ops = defaultdict(dict)  # (filter, scalar) -> n -> total ops
    times = defaultdict(dict)  # (filter, profile label) -> n -> seconds
    m_of = {}
    p_value = None
    with open(src, newline="") as f:
        for row in csv.DictReader(f):
            n = int(row["n"])
            ops[(row["filter"], row["scalar"])][n] = int(row["total"])
            m_of[n] = int(row["m"])
            p_value = row["p"]
            label = "%s %s (%s)" % (row["mcu"], row["scalar"], row["basis"])
            times[(row["filter"], label)][n] = float(row["time_s"])
    if not ops:
        sys.stderr.write("plot_complexity.py: no rows in %s\n" % src)
        return 1

    scalars = sorted({s for (_, s) in ops})
    scalar = "float" if "float" in scalars else scalars[0]
    filters = []
    for flt, _ in ops:
        if flt not in filters:
            filters.append(flt)
    labels = sorted({lab for (_, lab) in times})

    panels = 1 + len(filters)
    cols = min(panels, 4)
    rows = (panels + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, 4.0 * rows), squeeze=False)
    flat = [a for r in axes for a in r]

    ax = flat[0]
    for flt in filters:
        series = ops.get((flt, scalar))
        if series:
            ns = sorted(series)
            ax.plot(ns, [series[n] for n in ns], marker=".", label=flt)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("n (states)")
    ax.set_ylabel("operations per step (add+mul+div+sqrt)")
    ax.set_title("operations per step (%s), m=min(%d,n), p=%s" % (scalar, max(m_of.values()), p_value),
                 fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)

    limit_ms = budget / rate * 1e3
    for i, flt in enumerate(filters, start=1):
        ax = flat[i]
        for lab in labels:
            series = times.get((flt, lab))
            if series:
                ns = sorted(series)
                ax.plot(ns, [series[n] * 1e3 for n in ns], label=lab)
        ax.axhline(limit_ms, color="k", linestyle="--", linewidth=0.8,
                   label="%.3g %% of %.3g Hz" % (budget * 100, rate))
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("n (states)")
        ax.set_ylabel("predicted time per step (ms)")
        ax.set_title("%s: predicted time per MCU" % flt, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        if i == 1:
            ax.legend(fontsize=6)
    for ax in flat[panels:]:
        ax.axis("off")

    fig.tight_layout()
    fig.savefig(dst, dpi=100)
    print("plot_complexity.py: wrote %s" % dst)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
