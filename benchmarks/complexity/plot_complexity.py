"""Plot the complexity benchmark's sweep: operations per step against n for each filter (log
scale), and the predicted time per step on each MCU profile.

usage: plot_complexity.py complexity.csv complexity.png

Reads the CSV written by complexity_benchmark (one row per filter, scalar, n and cost profile).
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    src, dst = argv[1], argv[2]
    ops = defaultdict(dict)  # (filter, scalar) -> n -> total ops
    times = defaultdict(dict)  # (filter, profile label) -> n -> seconds
    m_of = {}
    p_value = None
    with open(src, newline="") as f:
        for row in csv.DictReader(f):
            n = int(row["n"])
            key = (row["filter"], row["scalar"])
            ops[key][n] = int(row["total"])
            m_of[n] = int(row["m"])
            p_value = row["p"]
            label = "%s %s (%s)" % (row["mcu"], row["scalar"], row["basis"])
            times[(row["filter"], label)][n] = float(row["time_s"])
    if not ops:
        sys.stderr.write("plot_complexity.py: no rows in %s\n" % src)
        return 1

    scalars = sorted({s for (_, s) in ops})
    scalar = "float" if "float" in scalars else scalars[0]
    filters = sorted({f for (f, _) in ops})
    labels = sorted({lab for (_, lab) in times})

    ncols = 1 + len(labels)
    cols = min(ncols, 4)
    rows = (ncols + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False)
    flat = [a for r in axes for a in r]

    ax = flat[0]
    for flt in filters:
        series = ops.get((flt, scalar))
        if not series:
            continue
        ns = sorted(series)
        ax.plot(ns, [series[n] for n in ns], marker=".", label=flt)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("n (states)")
    ax.set_ylabel("operations per step (add+mul+div+sqrt)")
    ax.set_title("operations per step, %s, m=min(%d,n), p=%s" % (scalar, max(m_of.values()), p_value))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)

    for i, lab in enumerate(labels, start=1):
        ax = flat[i]
        for flt in filters:
            series = times.get((flt, lab))
            if not series:
                continue
            ns = sorted(series)
            ax.plot(ns, [series[n] * 1e3 for n in ns], marker=".", label=flt)
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("n (states)")
        ax.set_ylabel("predicted time per step (ms)")
        ax.set_title(lab, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    for ax in flat[ncols:]:
        ax.axis("off")

    fig.tight_layout()
    fig.savefig(dst, dpi=110)
    print("plot_complexity.py: wrote %s" % dst)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
