"""Recorded BROAD data as an LSM6DS3 at 26 Hz would deliver it: raw register LSB.

The firmware runs the IMU at 26 Hz output rate, +-500 dps and +-4 g
(examples/stm32l053/lsm6ds3.hpp). The recording is at 285.714 Hz (dt = 3.5 ms), so each 26 Hz
output is the mean of the recording samples in its 1/26 s window (the sensor's own digital
low-pass does much the same; the mean keeps the integral of the gyro rate over the window,
which is what the filter integrates). Values are then quantised to the sensor's LSB and
saturated to int16. The sensor frame is taken to be the recording's sensor frame.

Output rows: gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z (int16 LSB). The same file feeds
the emulator (through the I2C register model) and the host reference build, so both see the
identical integers.
"""

from __future__ import annotations

import csv
import math

RATE_HZ = 26.0
GYRO_DPS_PER_LSB = 17.50e-3
ACCEL_G_PER_LSB = 0.122e-3
STANDARD_GRAVITY = 9.80665


def _lsb(value: float, per_lsb: float) -> int:
    raw = int(math.floor(value / per_lsb + 0.5))
    return max(-32768, min(32767, raw))


def convert(csv_path: str, duration_s: float | None = None, gyro_bias_dps: float = 0.0,
            rate_hz: float = RATE_HZ) -> list[tuple[int, int, int, int, int, int]]:
    """Decimated raw samples from a BROAD-format CSV (t_s, gyr_*, acc_* columns)."""
    samples = []
    window = 1.0 / rate_hz
    acc_sum = [0.0] * 6
    count = 0
    index = 0
    with open(csv_path, newline="") as f:
        reader = csv.DictReader(f)
        for row in reader:
            t = float(row["t_s"])
            if duration_s is not None and t >= duration_s:
                break
            # Sample i of the recording belongs to output k when t_i lies in [k, k+1) windows.
            while t >= (index + 1) * window:
                if count:
                    samples.append(_finish(acc_sum, count, gyro_bias_dps))
                acc_sum = [0.0] * 6
                count = 0
                index += 1
            values = [float(row[c]) for c in ("gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z")]
            if any(math.isnan(v) for v in values):
                continue
            for i, v in enumerate(values):
                acc_sum[i] += v
            count += 1
    return samples


def _finish(acc_sum, count, gyro_bias_dps):
    mean = [v / count for v in acc_sum]
    gyro = [_lsb(math.degrees(w) + (gyro_bias_dps if i == 0 else 0.0), GYRO_DPS_PER_LSB)
            for i, w in enumerate(mean[:3])]
    accel = [_lsb(a / STANDARD_GRAVITY, ACCEL_G_PER_LSB) for a in mean[3:]]
    return tuple(gyro + accel)


def write(samples, path: str):
    with open(path, "w") as f:
        for s in samples:
            f.write(",".join(str(v) for v in s) + "\n")


def read(path: str):
    with open(path) as f:
        return [tuple(int(v) for v in line.split(",")) for line in f if line.strip()]
