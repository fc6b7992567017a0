#!/usr/bin/python3
"""Plots of the tilt demo's estimates (run by tilt_demo; needs numpy and matplotlib).

usage: plot_tilt.py OUTPUT_DIR

Reads OUTPUT_DIR/tilt_<mode>_<rate>_inj<bias>_<filter>_<scalar>.csv and writes, per mode,
rate and injected bias, one PNG with three panels (estimate against reference, error, bias
estimate against its reference), the filters on double overlaid, plus one PNG comparing the
scalars of one filter (difference to double).
"""
import glob
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

NAME = re.compile(r"tilt_(?P<mode>[a-z]+)_(?P<rate>[0-9.]+Hz)_inj(?P<inj>[-+0-9.]+)_(?P<filter>[a-z]+)_(?P<scalar>[a-z0-9_]+)\.csv$")
COLORS = {"kf": "C0", "ekf": "C1", "ukf": "C2", "hybrid": "C3",
          "double": "C0", "float": "C1", "q16_16": "C2", "q1_31": "C3"}


def load(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: data[:, i] for i, n in enumerate(names)}


def unjump(a):
    """Breaks the line where an angle wraps between +180 and -180 deg."""
    a = np.array(a, dtype=float)
    jumps = np.where(np.abs(np.diff(a)) > 180.0)[0]
    a[jumps + 1] = np.nan
    return a


def main(out):
    runs = {}
    for path in sorted(glob.glob(os.path.join(out, "tilt_*.csv"))):
        m = NAME.search(os.path.basename(path))
        if m:
            runs[(m["mode"], m["rate"], m["inj"], m["filter"], m["scalar"])] = path
    groups = sorted({k[:3] for k in runs})
    written = []
    for mode, rate, inj in groups:
        doubles = {k[3]: v for k, v in runs.items() if k[:3] == (mode, rate, inj) and k[4] == "double"}
        if not doubles:
            doubles = {k[3] + "/" + k[4]: v for k, v in runs.items() if k[:3] == (mode, rate, inj)}
        fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        ref_drawn = False
        for name, path in sorted(doubles.items()):
            d = load(path)
            t = d["t_s"]
            color = COLORS.get(name.split("/")[0], None)
            if not ref_drawn:
                ax[0].plot(t, unjump(d["theta_ref_deg"]), "k", lw=1.6, label="reference (OMC)")
                ax[2].plot(t, d["bias_ref_deg_s"], "k", lw=1.2, label="bias reference")
                ref_drawn = True
            ax[0].plot(t, unjump(d["theta_est_deg"]), lw=0.7, color=color, label=name)
            err = np.where(d["in_mask"] == 1, d["error_deg"], np.nan)
            ax[1].plot(t, err, lw=0.6, color=color, label=name)
            ax[2].plot(t, d["bias_est_deg_s"], lw=0.8, color=color, label=name)
        ax[0].set_ylabel("angle (deg)")
        ax[1].set_ylabel("error (deg)\n(evaluation mask)")
        ax[2].set_ylabel("gyro bias (deg/s)")
        ax[2].set_xlabel("time (s)")
        ax[0].legend(loc="lower left", fontsize=7, ncol=3)
        ax[2].legend(loc="upper right", fontsize=7, ncol=3)
        ax[1].axhline(0, color="k", lw=0.5)
        for a in ax:
            a.grid(alpha=0.3)
            a.axvspan(100, 153, color="0.9", zorder=0)
        lo = float(inj) - 0.3
        ax[2].set_ylim(min(lo, -0.1), float(inj) + 0.8)
        fig.suptitle("tilt, %s mode, %s, injected bias %s deg/s (grey: 3D motion)" % (mode, rate, inj), fontsize=10)
        fig.tight_layout()
        png = os.path.join(out, "tilt_%s_%s_inj%s.png" % (mode, rate, inj))
        fig.savefig(png, dpi=72)
        plt.close(fig)
        written.append(png)

        # Scalars of each filter against double.
        filters = sorted({k[3] for k in runs if k[:3] == (mode, rate, inj)})
        scalars = sorted({k[4] for k in runs if k[:3] == (mode, rate, inj)} - {"double"})
        if scalars and doubles:
            fig, ax = plt.subplots(len(filters), 1, figsize=(8, 1.8 * len(filters) + 0.6), sharex=True, squeeze=False)
            for i, f in enumerate(filters):
                if (mode, rate, inj, f, "double") not in runs:
                    continue
                base = load(runs[(mode, rate, inj, f, "double")])
                for s in scalars:
                    key = (mode, rate, inj, f, s)
                    if key not in runs:
                        continue
                    d = load(runs[key])
                    diff = (d["theta_est_deg"] - base["theta_est_deg"] + 180.0) % 360.0 - 180.0
                    ax[i][0].plot(d["t_s"], diff, lw=0.6, color=COLORS.get(s), label=s)
                ax[i][0].set_ylabel("%s\n(deg)" % f)
                ax[i][0].grid(alpha=0.3)
                ax[i][0].set_ylim(-0.5, 0.5)
            ax[0][0].legend(loc="upper left", fontsize=7, ncol=3)
            ax[-1][0].set_xlabel("time (s)")
            fig.suptitle("angle minus the double-precision angle, %s mode, %s, bias %s deg/s" % (mode, rate, inj), fontsize=10)
            fig.tight_layout()
            png = os.path.join(out, "tilt_scalars_%s_%s_inj%s.png" % (mode, rate, inj))
            fig.savefig(png, dpi=72)
            plt.close(fig)
            written.append(png)
    for p in written:
        print("plot: %s" % p)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
