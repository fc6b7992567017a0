#!/usr/bin/env python3
"""Lists the rests of a recording: the known angles a calibration could use.

A rest is a run of samples whose gyro norm stays below a threshold for at least a minimum
duration. For each rest it prints the time span, the mean accelerometer angle atan2(a_y, a_z),
the mean reference angle theta_x_ref_deg, the out-of-plane angle and |a|.

Why it matters (docs/tilt.md, "Calibration mode"): at a known angle theta the accelerometer reads
a_z = o_z + s g cos(theta), so the offset o_z and the scale s are separable only between rests
whose cos(theta) differ (and likewise o_y and s through sin(theta)).

    /usr/bin/python3 examples/tilt/find_rests.py [CSV] [--gyro DEG_PER_S] [--min-duration S]
"""
import argparse
import os

import numpy as np


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", nargs="?",
                        default=os.path.join(here, "data", "02_undisturbed_slow_rotation_B.csv"))
    parser.add_argument("--gyro", type=float, default=3.0, help="gyro norm threshold, deg/s")
    parser.add_argument("--min-duration", type=float, default=0.3, help="seconds")
    args = parser.parse_args()

    d = np.genfromtxt(args.csv, delimiter=",", names=True)
    t = d["t_s"]
    gyro = np.degrees(np.sqrt(d["gyr_x"] ** 2 + d["gyr_y"] ** 2 + d["gyr_z"] ** 2))
    still = gyro < args.gyro
    # Run boundaries of the still mask.
    edges = np.flatnonzero(np.diff(np.concatenate(([0], still.astype(int), [0]))))
    print(f"rests with |gyro| < {args.gyro} deg/s for >= {args.min_duration} s:")
    print("  from s    to s   dur s  acc angle deg  ref angle deg  oop deg  |a| m/s^2")
    for i, j in zip(edges[0::2], edges[1::2]):
        if t[j - 1] - t[i] < args.min_duration:
            continue
        acc = np.degrees(np.arctan2(d["acc_y"][i:j], d["acc_z"][i:j]))
        ref = d["theta_x_ref_deg"][i:j]
        oop = d["oop_x_deg"][i:j]
        norm = np.sqrt(d["acc_x"][i:j] ** 2 + d["acc_y"][i:j] ** 2 + d["acc_z"][i:j] ** 2)
        ref_mean = np.nanmean(ref) if np.any(np.isfinite(ref)) else float("nan")
        oop_mean = np.nanmean(oop) if np.any(np.isfinite(oop)) else float("nan")
        print(f"{t[i]:8.2f} {t[j - 1]:7.2f} {t[j - 1] - t[i]:7.2f} {np.mean(acc):14.2f} "
              f"{ref_mean:14.2f} {oop_mean:8.2f} {np.mean(norm):10.3f}")


if __name__ == "__main__":
    main()
